#!/usr/bin/env python3
"""Per-character table of an `isorig eval --json` report, and two reports side by side.

    ./target/release/isorig eval ../shared/bench --methods isorig --json -q > before.json
    python3 scripts/bench_table.py before.json                 # one table
    python3 scripts/bench_table.py before.json after.json      # side by side
    python3 scripts/bench_table.py before.json after.json -p   # and every pose that moved

Per character: poses refused, the limb joints' mean and largest error and the
other joints' mean (% of height, as PROTOCOL.md scores them), over the poses
rigged. Only the standard library: it runs wherever the eval does.
"""
import json
import sys

LIMB = {f"{j}_{s}" for j in ("elbow", "wrist", "knee", "ankle") for s in "lr"}


def load(path):
    poses = {}
    for r in json.load(open(path))["poses_detail"]:
        if r["has_ground_truth"]:
            errors = {k: v for k, v in (r.get("errors") or {}).items() if v is not None}
            poses[(r["model"], r["pose"])] = errors if r["ok"] else None
    return poses


def mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


def limb_mean(errors):
    return None if errors is None else mean([v for k, v in errors.items() if k in LIMB])


def per_model(poses):
    out = {}
    for (model, _), errors in poses.items():
        s = out.setdefault(model, {"refused": 0, "limb": [], "other": []})
        if errors is None:
            s["refused"] += 1
            continue
        s["limb"] += [v for k, v in errors.items() if k in LIMB]
        s["other"] += [v for k, v in errors.items() if k not in LIMB]
    return out


def row(s):
    if s is None:
        return f"{'-':>7} {'-':>7} {'-':>6} {'-':>6}"
    return (
        f"{s['refused']:7} {mean(s['limb']):7.2f} "
        f"{max(s['limb'], default=float('nan')):6.1f} {mean(s['other']):6.2f}"
    )


def main(args):
    files = [a for a in args if not a.startswith("-")]
    if not 1 <= len(files) <= 2:
        sys.exit(__doc__)
    reports = [load(f) for f in files]
    tables = [per_model(r) for r in reports]
    head = f"{'refused':>7} {'limb':>7} {'max':>6} {'other':>6}"
    print(f"{'model':18} " + " | ".join([head] * len(tables)))
    for model in sorted(set().union(*tables)):
        print(f"{model:18} " + " | ".join(row(t.get(model)) for t in tables))
    if len(reports) == 2 and "-p" in args:
        show = lambda x: "refused" if x is None else f"{x:.2f}"
        for key in sorted(reports[0]):
            a, b = limb_mean(reports[0][key]), limb_mean(reports[1].get(key))
            if a != b:
                print(f"  {key[0]:18} {key[1]:30} {show(a):>8} -> {show(b):>8}")


if __name__ == "__main__":
    main(sys.argv[1:])
