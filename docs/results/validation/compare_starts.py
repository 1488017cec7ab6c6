#!/usr/bin/env python3
"""Paired comparisons of `experiment scatter` runs of one scenario with different control starts.

    python3 compare_starts.py K1_SCATTER.csv K4_SCATTER.csv K4_SPLIT_SCATTER.csv

For each method (task2morph-f: `loss_predicted_p`, diffhand-f: `loss_p_ones`) the mean over tasks
of (K = 4 − K = 1) and (K = 4 split − K = 1) with a 95% bootstrap interval (10000 resamples, seed
0), and how often the prediction's side of the K = 4 split run agrees with the K = 1 verdict.
"""

import csv
import random
import sys


def rows(path):
    return {int(r["task"]): r for r in csv.DictReader(open(path))}


def boot(d, n=10000, seed=0):
    rng = random.Random(seed)
    means = sorted(sum(rng.choice(d) for _ in d) / len(d) for _ in range(n))
    return sum(d) / len(d), means[int(0.025 * n)], means[int(0.975 * n) - 1]


def main():
    k1, k4, k4s = (rows(p) for p in sys.argv[1:4])
    tasks = sorted(k1)
    for col, name in (("loss_predicted_p", "task2morph-f"), ("loss_p_ones", "diffhand-f")):
        for other, label in ((k4, "K=4"), (k4s, "K=4 split")):
            d = [float(other[t][col]) - float(k1[t][col]) for t in tasks]
            m, lo, hi = boot(d)
            lower = sum(1 for x in d if x < 0)
            print(f"{name}: {label} - K=1 = {m:.0f} [{lo:.0f}, {hi:.0f}], lower on {lower}/{len(d)}")
    for other, label in ((k4, "K=4"), (k4s, "K=4 split")):
        same = sum(1 for t in tasks if k1[t]["prediction_better"] == other[t]["prediction_better"])
        print(f"verdict (prediction better) the same as K=1's on {same}/{len(tasks)} tasks ({label})")


if __name__ == "__main__":
    main()
