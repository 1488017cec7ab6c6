#!/usr/bin/env python3
"""A raced two-start schedule, simulated exactly from `experiment curves` runs (docs/mapping.md,
"Racing the two starts").

The two-start schedule runs the joint start and the controls-only start side by side to the end
and keeps the lower. A race stops the start whose best loss after E episodes is higher and gives
the rest of the run to the other. Neither start's trajectory depends on the other, so the race is
simulated exactly from a curves run: a two-start run's `losses` are its two starts' episodes
interleaved (joint, controls-only, joint, ...), and its controls-only start is, episode for
episode, the run of the frozen method beside it (`task2morph-f` for `task2morph`, `diffhand-f`
for `schedule-p1`; checked on every task). So for each task the script splits the two starts,
cuts the loser at E episodes, and reports, for task2morph's race and schedule-p1's race, the
paired differences the issue's bars name: against diffhand (final, and at diffhand's episodes)
and against schedule-p1's race (the prediction's own gain).

    python3 race_starts.py RUN_DIR/results.json [MORE/results.json ...] [--episodes 4,8,12,16]

Several files are pooled (their tasks together). Intervals: 95% percentile bootstrap of the mean
(10,000 resamples, seed 1) and 95% Wilson for the share of tasks.
"""

import argparse
import json
import math
import random


def wilson(k, n, z=1.96):
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)


def bootstrap(d, resamples=10000, seed=1):
    rng = random.Random(seed)
    n = len(d)
    means = sorted(sum(d[rng.randrange(n)] for _ in range(n)) / n for _ in range(resamples))
    return (sum(d) / n, means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1])


def split_starts(two_start, controls_only):
    """The joint start's episodes of a two-start run whose controls-only start is `controls_only`."""
    n_b = len(controls_only)
    n_a = len(two_start) - n_b
    order = []
    for j in range(max(n_a, n_b)):
        if j < n_a:
            order.append("a")
        if j < n_b:
            order.append("b")
    joint = [x for x, w in zip(two_start, order) if w == "a"]
    other = [x for x, w in zip(two_start, order) if w == "b"]
    if other != controls_only:
        raise SystemExit("a two-start run's controls-only episodes differ from its frozen method's")
    return joint


def race(joint, controls_only, e):
    """The episode losses of the race cut at `e` episodes per start (ties keep the joint start)."""
    head = []
    for j in range(e):
        if j < len(joint):
            head.append(joint[j])
        if j < len(controls_only):
            head.append(controls_only[j])
    keep_joint = min(joint[:e]) <= min(controls_only[:e])
    return head + (joint[e:] if keep_joint else controls_only[e:]), keep_joint


def merged_runs(paths):
    """Each task's runs by method, the files of one scenario and seed joined by task index (a
    run of some methods and a run of the others on the same tasks), other files pooled."""
    by_task = {}
    for path in paths:
        d = json.load(open(path))
        for o in d["outcomes"]:
            key = (d["scenario"], d["seed"], o["index"])
            runs = by_task.setdefault(key, {})
            for r in o["runs"]:
                if r["method"] in runs and runs[r["method"]] != r["losses"]:
                    raise SystemExit(f"{path}: task {o['index']}'s {r['method']} differs between files")
                runs[r["method"]] = r["losses"]
    return [by_task[k] for k in sorted(by_task)]


def cross(controls_only_pred, joint_p1):
    """The cross schedule's episode losses: the controls-only start at P_pred and the joint start
    from P = 1 side by side (interleaved, as a two-start run records them)."""
    out = []
    for j in range(max(len(controls_only_pred), len(joint_p1))):
        if j < len(joint_p1):
            out.append(joint_p1[j])
        if j < len(controls_only_pred):
            out.append(controls_only_pred[j])
    return out


def best(losses, upto=None):
    return min(losses[: len(losses) if upto is None else upto])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", nargs="+")
    ap.add_argument("--episodes", default="4,8,12,16,24")
    a = ap.parse_args()
    tasks = []
    for runs in merged_runs(a.results):
        tasks.append(
            {
                "t2m": split_starts(runs["task2morph"], runs["task2morph-f"]),
                "t2m_f": runs["task2morph-f"],
                "sp1": split_starts(runs["schedule-p1"], runs["diffhand-f"]),
                "dh_f": runs["diffhand-f"],
                "dh": runs["diffhand"],
                "t2m_two": runs["task2morph"],
                "sp1_two": runs["schedule-p1"],
            }
        )
    n = len(tasks)
    print(f"{n} tasks; diffhand's mean episodes {sum(len(t['dh']) for t in tasks) / n:.0f}")
    print(
        "| schedule | t2m episodes | t2m − diffhand | lower on | at diffhand's episodes "
        "| t2m − schedule-p1 (same schedule) | at its episodes | joint kept |"
    )
    print("|---|---|---|---|---|---|---|---|")

    def row(name, t2m_runs, sp1_runs, kept):
        ep = sum(len(r) for r in t2m_runs) / n
        d = [best(r) - best(t["dh"]) for r, t in zip(t2m_runs, tasks)]
        k = sum(x < 0 for x in d)
        lo, hi = wilson(k, n)
        eq = [best(r, len(t["dh"])) - best(t["dh"]) for r, t in zip(t2m_runs, tasks)]
        g = [best(r) - best(s) for r, s in zip(t2m_runs, sp1_runs)]
        geq = [best(r, len(s)) - best(s) for r, s in zip(t2m_runs, sp1_runs)]
        fmt = lambda m: f"{m[0]:+.0f} [{m[1]:+.0f}, {m[2]:+.0f}]"
        print(
            f"| {name} | {ep:.0f} | {fmt(bootstrap(d))} | {100 * k / n:.0f}% [{100 * lo:.0f}, "
            f"{100 * hi:.0f}] | {fmt(bootstrap(eq))} | {fmt(bootstrap(g))} | {fmt(bootstrap(geq))} "
            f"| {kept} |"
        )

    row("two starts (today)", [t["t2m_two"] for t in tasks], [t["sp1_two"] for t in tasks], "—")
    row("joint start alone", [t["t2m"] for t in tasks], [t["sp1"] for t in tasks], "100%")
    row("controls only alone", [t["t2m_f"] for t in tasks], [t["dh_f"] for t in tasks], "0%")
    crossed = [cross(t["t2m_f"], t["sp1"]) for t in tasks]
    kept = sum(best(t["sp1"]) <= best(t["t2m_f"]) for t in tasks)
    row(
        "cross: controls only at P_pred, joint from P = 1",
        crossed,
        [t["sp1_two"] for t in tasks],
        f"{100 * kept / n:.0f}%",
    )
    kept = sum(best(t["dh"]) <= best(t["t2m_f"]) for t in tasks)
    row(
        "cross, the joint start unprotected (diffhand's run)",
        [cross(t["t2m_f"], t["dh"]) for t in tasks],
        [cross(t["dh_f"], t["dh"]) for t in tasks],
        f"{100 * kept / n:.0f}%",
    )
    for e in [int(x) for x in a.episodes.split(",")]:
        t2m, sp1, kept = [], [], 0
        for t in tasks:
            r, kj = race(t["t2m"], t["t2m_f"], e)
            t2m.append(r)
            kept += kj
            sp1.append(race(t["sp1"], t["dh_f"], e)[0])
        row(f"race, cut at {e} episodes", t2m, sp1, f"{100 * kept / n:.0f}%")


if __name__ == "__main__":
    main()
