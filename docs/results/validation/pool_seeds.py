#!/usr/bin/env python3
"""Fig. 5 pooled over several validation seeds, per model, and the paired differences between
models (docs/mapping.md, "Two passes, and the judged targets in a cold refit").

Each argument is LABEL=CSV[,CSV...]: one model's `experiment scatter --control-starts 4` files,
one per seed, in the same seed order for every model. The tasks of all files are pooled; every
model must have the same tasks, and its diffhand-f runs must equal the first model's (they do
not depend on the model).

    python3 pool_seeds.py bundled=turn_wheel_seed2_k4_bundled.csv,turn_wheel_seed1_k4_bundled.csv \\
        one_pass=turn_wheel_seed2_k4_objective_k4.csv,turn_wheel_seed1_k4_objective_k4.csv
"""

import sys

from judge_models import boot, judged, load, starts, wilson

PROTOCOLS = ("start 0", "mean of 4")


def pooled(paths):
    rows = []
    for path in paths:
        table = load(path)
        rows.extend(table[t] for t in sorted(table))
    return rows


def main():
    runs = [arg.split("=", 1) for arg in sys.argv[1:]]
    if len(runs) < 2 or any(len(r) != 2 for r in runs):
        sys.exit(__doc__)
    models = [(label, pooled(paths.split(","))) for label, paths in runs]
    first_label, first = models[0]
    for label, rows in models[1:]:
        if len(rows) != len(first):
            sys.exit(f"{label}: {len(rows)} tasks, {first_label} has {len(first)}")
        for a, b in zip(rows, first):
            if starts(a, "p_ones") != starts(b, "p_ones"):
                sys.exit(f"{label}: diffhand-f differs from {first_label}'s on task {a['task']}")
    print(f"{len(first)} tasks pooled; diffhand-f equal in every run")
    for protocol in PROTOCOLS:
        print(f"\n{protocol}: task2morph-f − diffhand-f")
        for label, rows in models:
            d = [judged(starts(r, "predicted"), protocol) - judged(starts(r, "p_ones"), protocol) for r in rows]
            share, lo, hi = wilson(sum(x < 0 for x in d), len(d))
            mean, mlo, mhi = boot(d)
            print(f"  {label}: lower on {share:.0f}% [{lo:.0f}, {hi:.0f}], mean {mean:+.0f} [{mlo:+.0f}, {mhi:+.0f}]")
        print(f"{protocol}: paired, task2morph-f's loss a − b")
        for i, (a, ra) in enumerate(models):
            for b, rb in models[:i]:
                d = [judged(starts(x, "predicted"), protocol) - judged(starts(y, "predicted"), protocol) for x, y in zip(ra, rb)]
                mean, lo, hi = boot(d)
                print(f"  {a} − {b}: {mean:+.0f} [{lo:+.0f}, {hi:+.0f}], lower on {sum(x < 0 for x in d)}/{len(d)}")


if __name__ == "__main__":
    main()
