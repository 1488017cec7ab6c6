#!/usr/bin/env python3
"""Fig. 5 of several mappings on the same validation tasks, under three protocols.

    python3 judge_models.py LABEL=SCATTER_DIR [LABEL=SCATTER_DIR ...]

Every SCATTER_DIR is an `experiment scatter --control-starts 4` run of one scenario on the same
seed and tasks (only the `--model` differs), so its `scatter.csv` holds each task's four
controls-only final losses per method (`predicted_start0..3`: task2morph-f, `p_ones_start0..3`:
diffhand-f). The diffhand-f runs do not depend on the model: they are checked equal across runs.

Per model and protocol, task2morph-f against diffhand-f: the share of tasks where it is lower
(95% Wilson interval) and the mean difference (95% bootstrap interval, 10000 resamples, seed 0):

- `start 0`: Fig. 5's protocol (one control start, the paper's);
- `mean of 4`: each method's mean over the four control starts (the noise-free version of
  issue 31 §1, the expected outcome over control starts);
- `best of 4`: the lowest of the four (`--control-starts 4`'s own summary).

Then each model against the first one, paired on the tasks: task2morph-f's mean-of-4 loss, model
minus first, with its interval and how often it is lower.
"""

import csv
import math
import os
import random
import sys

PROTOCOLS = ("start 0", "mean of 4", "best of 4")


def load(path):
    csv_path = path if path.endswith(".csv") else os.path.join(path, "scatter.csv")
    with open(csv_path) as f:
        return {int(r["task"]): r for r in csv.DictReader(f)}


def starts(row, method):
    return [float(row[f"{method}_start{k}"]) for k in range(4)]


def judged(losses, protocol):
    if protocol == "start 0":
        return losses[0]
    if protocol == "mean of 4":
        return sum(losses) / len(losses)
    return min(losses)


def boot(d, n=10000, seed=0):
    rng = random.Random(seed)
    means = sorted(sum(rng.choice(d) for _ in d) / len(d) for _ in range(n))
    return sum(d) / len(d), means[int(0.025 * n)], means[int(0.975 * n) - 1]


def wilson(k, n, z=1.96):
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return 100 * p, 100 * (mid - half), 100 * (mid + half)


def main():
    runs = [arg.split("=", 1) for arg in sys.argv[1:]]
    if not runs or any(len(r) != 2 for r in runs):
        sys.exit(__doc__)
    tables = [(label, load(path)) for label, path in runs]
    tasks = sorted(set.intersection(*(set(t) for _, t in tables)))
    first = tables[0][1]
    for label, table in tables[1:]:
        for t in tasks:
            if starts(table[t], "p_ones") != starts(first[t], "p_ones"):
                sys.exit(f"{label}: diffhand-f differs from {tables[0][0]}'s on task {t}")
    print(f"{len(tasks)} tasks; diffhand-f equal in every run")
    print("| model | protocol | task2morph-f lower on [95%] | mean(task2morph-f − diffhand-f) [95%] |")
    print("|---|---|---|---|")
    for label, table in tables:
        for protocol in PROTOCOLS:
            d = [
                judged(starts(table[t], "predicted"), protocol)
                - judged(starts(table[t], "p_ones"), protocol)
                for t in tasks
            ]
            share, lo, hi = wilson(sum(1 for x in d if x < 0), len(d))
            m, mlo, mhi = boot(d)
            print(f"| {label} | {protocol} | {share:.0f}% [{lo:.0f}, {hi:.0f}] "
                  f"| {m:+.0f} [{mlo:+.0f}, {mhi:+.0f}] |")
    base_label = tables[0][0]
    for label, table in tables[1:]:
        d = [
            judged(starts(table[t], "predicted"), "mean of 4")
            - judged(starts(first[t], "predicted"), "mean of 4")
            for t in tasks
        ]
        m, lo, hi = boot(d)
        lower = sum(1 for x in d if x < 0)
        print(f"{label} − {base_label}, task2morph-f mean of 4: {m:+.0f} [{lo:+.0f}, {hi:+.0f}], "
              f"lower on {lower}/{len(d)}")


if __name__ == "__main__":
    main()
