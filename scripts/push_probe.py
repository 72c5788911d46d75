#!/usr/bin/env python
"""Push probe (issue 12): the largest recovered impulse per setting by the experiment's own
`push_trial` (0.5 m/s, robot limits, mid left stance at 3.155 s, 10 s window, converged at its
end), for forward/backward/left/right and 0.2 s / 0.8 s. Coarse upward scan in steps of
--step N s from --step, then bisection between the last recovered level and the first failing
one to --tol N s. Run-config overrides as key=value (JSON values), e.g. planner.step_length_max_m=1.0.

usage: .venv/bin/python scripts/push_probe.py [--workers 2] [--tol 5] [--only 0:0.2,90:0.8] [key=value ...]
Prints one line per setting (J_max recovered, first failing impulse) and a JSON summary.
With --grid J1,J2,... every listed level of every setting is simulated instead (no scan, no
bisection) and printed as a string, o = recovered, x = not (the recovered set is not monotone
near the limit, docs/mujoco_run.md)."""
from __future__ import annotations

import argparse
import json
import sys
from multiprocessing import Pool

from runsim.experiments.robot import push_trial

SETTINGS = [(0.0, 0.2), (0.0, 0.8), (180.0, 0.2), (180.0, 0.8), (90.0, 0.2), (90.0, 0.8), (-90.0, 0.2), (-90.0, 0.8)]


def trial(args: tuple[float, float, float, dict]) -> dict:
    a, d, j, ov = args
    c = {"angle_deg": a, "duration_s": d, "cop_adaptation": True, "impulse_ns": j, "window_s": 10.0,
         "require_converged": True, "push_after_s": 3.0, "nocop_switch_s": 2.0, "overrides": ov}
    r = push_trial(c, 0)
    return {"j": j, "ok": bool(r["recovered"]), "fell_at": r["fell_at_s"], "reason": r["reason"],
            "adj_mm": r["final_adjustment_mm"]}


def probe(a: float, d: float, ov: dict, step: float, tol: float, hi_max: float, first: float = 0.0) -> dict:
    lo, hi, log = 0.0, None, []
    j = first if first > 0 else step
    while j <= hi_max:
        r = trial((a, d, j, ov))
        log.append(r)
        if not r["ok"]:
            hi = j
            break
        lo = j
        j += step
    while hi is not None and hi - lo > tol + 1e-9:
        m = 0.5 * (lo + hi)
        r = trial((a, d, m, ov))
        log.append(r)
        if r["ok"]:
            lo = m
        else:
            hi = m
    return {"angle_deg": a, "duration_s": d, "recovered_ns": lo, "fails_ns": hi, "trials": log}


def _probe(args: tuple) -> dict:
    return probe(*args)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--step", type=float, default=10.0)
    ap.add_argument("--tol", type=float, default=5.0)
    ap.add_argument("--max", type=float, default=200.0)
    ap.add_argument("--only", default="", help="angle:duration,... (default: the 8 settings)")
    ap.add_argument("--from", dest="first", type=float, default=0.0,
                    help="first coarse level (default --step; a screen: the levels below it are not tried)")
    ap.add_argument("--grid", default="", help="J1,J2,...: simulate exactly these levels per setting")
    ap.add_argument("overrides", nargs="*")
    ns = ap.parse_args()
    ov = {k: json.loads(v) for k, v in (s.split("=", 1) for s in ns.overrides)}
    settings = SETTINGS if not ns.only else [tuple(float(x) for x in s.split(":")) for s in ns.only.split(",")]
    if ns.grid:
        levels = [float(x) for x in ns.grid.split(",")]
        jobs = [(a, d, j, ov) for a, d in settings for j in levels]
        with Pool(ns.workers) as pool:
            out = pool.map(trial, jobs, chunksize=1)
        for i, (a, d) in enumerate(settings):
            row = out[i * len(levels):(i + 1) * len(levels)]
            print(f"angle {a:6.1f} dt {d:.1f} s: {' '.join('o' if r['ok'] else 'x' for r in row)} "
                  f"({sum(r['ok'] for r in row)} of {len(row)} recovered; levels {ns.grid} N s)")
        print(json.dumps({"overrides": ov, "grid": levels, "results": [
            {"angle_deg": a, "duration_s": d, "recovered": [r["ok"] for r in out[i * len(levels):(i + 1) * len(levels)]]}
            for i, (a, d) in enumerate(settings)]}))
        return 0
    with Pool(ns.workers) as pool:
        res = pool.map(_probe, [(a, d, ov, ns.step, ns.tol, ns.max, ns.first) for a, d in settings], chunksize=1)
    for r in res:
        print(f"angle {r['angle_deg']:6.1f} dt {r['duration_s']:.1f} s: recovered {r['recovered_ns']:6.1f} N s, "
              f"falls {r['fails_ns']} ({' '.join(str(t['j']) + ('ok' if t['ok'] else 'F') for t in r['trials'])})")
    print(json.dumps({"overrides": ov, "results": [{k: r[k] for k in ("angle_deg", "duration_s", "recovered_ns", "fails_ns")}
                                                   for r in res]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
