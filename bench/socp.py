"""Benchmark `socp`: our conic solver vs Clarabel and QOCO on the project's SOCP shapes.

Run with ``scripts/bench socp`` (or ``PYTHONPATH=build/python python3 bench/socp.py``);
writes ``build/bench/socp.json`` ($GLOBALOPT_BENCH_DIR/socp.json) and prints a table.

What is solved. The B&B node relaxations of DESIGN.md §3 from ``globalopt.shapes`` (see its
docstring for how they are built: random realistic cameras, f ≈ 500 px, 1 px noise, the
projective chart / H₃₄ = 1 normalisation, every term scaled to depth 1 at the incumbent and
residuals in units of the incumbent's γ, node boxes of a mid-B&B node / a root γ-box / ±5–30 %
intervals, numerator bounds u_i = UB·U_i, finite variable bounds): triangulation k = 2, 5, 10,
36 views and resection k = 6, 20, 50, 100, 300 points, with the paper's convex envelope and the
L2_L2 norm by default (``--norm``, ``--relaxation`` pick others). Instance j of class (shape, k)
is seeded by the string "bench-socp-{shape}-{k}-{j}"; infeasible nodes (rare) are skipped
(counted in the table) so that every timed instance has an optimum, which QOCO — it has no
infeasibility detection — needs.

How it is timed. Every solver's own clock, setup included. Per instance, the best of ``--repeat``
(3) one-shot solves in a row, in each of ``--rounds`` (3) passes over all the classes, the
solvers in the same order every time (Clarabel, ours, QOCO); then the median over the instances:
  ours      'time_setup' + 'time_total' (C++ timers: analysis + symbolic factorisation, solve);
  Clarabel  solution.solve_time (Clarabel's timer; it covers setup — presolve, equilibration,
            KKT init — and solve, as its print_timers() shows);
  QOCO      setup_time_sec + solve_time_sec.
Why rounds: the machines this runs on have slow spells lasting seconds, which do not slow every
solver alike (in one, a class's times rose by 35 % for us, 27 % for QOCO and 8 % for Clarabel),
so that one pass measures partly the spell. An instance's time is its fastest round, for every
solver the same way, and a spell has to cover all of an instance's rounds to count. Each round's
ratio is printed under its class (and kept in the JSON); every round's answers are checked.
Tolerances: every solver at its defaults — ours and Clarabel 1e-8, QOCO 1e-7 (looser: QOCO
at 1e-8 often ends SOLVED_INACCURATE at 300 points, and the looser tolerance only makes the
comparison harder for us). Rotated cones are given to the peers as SOCs by the exact map
(u, v, w) ↦ ((u+v)/√2, (u−v)/√2, w).

Checks. Every instance's status and objective: ``all_agree`` = ours and Clarabel both optimal
with |ours − clarabel| ≤ 1e-6·(1 + |clarabel|) on every instance; ``max_rel_obj_diff`` is the
largest such relative difference. QOCO's objectives are checked the same way (SOLVED and
SOLVED_INACCURATE both count if the objective agrees; counts printed).

Warm start ("warm"). For each timed node: bisect its widest (relative width) branching
denominator interval (``shapes.child_node``: the child's box, re-propagated, new u_i; same
sparsity), then on one ``Solver`` set up for the parent: solve the parent, push the child's
numbers with update_c / update_h / update_g_values / update_bounds and solve the child —
cold (warm_start=False) and, on a second Solver, warm (warm_start=True). Reported: median
'time_total' (no setup: it is reused) and iterations both ways, per class and overall.

Per-iteration time: ``ours_per_iter_median_s`` = median of time_total / iterations (each
instance's fastest round); the table ends with the ratio resection k = 300 : k = 6 (issue 2 asks
≤ 60).
"""

import argparse
import json
import os
import pathlib
import statistics
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
from globalopt import shapes as S  # the build tree's copy: scripts/test and scripts/bench build first

from globalopt import conic  # noqa: E402

REL = 1e-6
CLASSES = [("triangulation", k) for k in S.TRIANGULATION_K] + [("resection", k) for k in S.RESECTION_K]


def median(xs):
    xs = [x for x in xs if x is not None and np.isfinite(x)]
    return float(statistics.median(xs)) if xs else float("nan")


def rel_diff(a, b):
    return abs(a - b) / (1.0 + abs(b))


def ours_once(p):
    args, kw = S.conic_args(p)
    r = conic.solve(*args, **kw)
    return r, r["time_setup"] + r["time_total"]


def best_of(fn, repeat):
    best, keep = None, None
    for _ in range(repeat):
        res, t = fn()
        if best is None or t < best:
            best, keep = t, res
    return keep, best


def make(shape, k, j, norm, relaxation):
    gen = S.triangulation_node if shape == "triangulation" else S.resection_node
    return gen(k, f"bench-socp-{shape}-{k}-{j}", norm=norm, relaxation=relaxation)


def warm_pair(p, child):
    """(cold result, warm result) of solving `child` on a Solver set up and solved for `p`."""
    return [S.solve_child_on_parent(p, child, warm) for warm in (False, True)]


def peer_once(solve, p):
    r = solve(p)
    return r, r["time"]


def time_instance(p, args, cl=None, t_cl=None):
    """One round of instance p: each solver's best of args.repeat, Clarabel's given if already run.
    The row's times are kept per round (``rounds``); summarise takes each solver's fastest."""
    if cl is None:
        cl, t_cl = best_of(lambda: peer_once(S.solve_clarabel, p), args.repeat)
    ours, t_ours = best_of(lambda: ours_once(p), args.repeat)
    qo, t_qo = best_of(lambda: peer_once(S.solve_qoco, p), args.repeat)
    d = rel_diff(ours["primal_objective"], cl["obj"]) \
        if ours["status"] == "OPTIMAL" and cl["status"] == "OPTIMAL" else float("inf")
    dq = rel_diff(qo["obj"], cl["obj"]) if qo["status"] in ("OPTIMAL", "ALMOST_OPTIMAL") else float("inf")
    per_it = ours["time_total"] / max(1, ours["iterations"])
    return dict(name=p["name"], ours_status=ours["status"], ours_it=ours["iterations"],
                cl_it=cl["iterations"], qo_it=qo["iterations"], qo_status=qo["status"], diff=d, qdiff=dq,
                rounds=[dict(ours=t_ours, cl=t_cl, qo=t_qo, ours_per_it=per_it)])


def retime(row, p, args):
    """Another round of an instance: its times join the row's rounds; the checks keep the worst."""
    again = time_instance(p, args)
    row["rounds"] += again["rounds"]
    if again["ours_status"] != "OPTIMAL":
        row["ours_status"] = again["ours_status"]
    if again["qo_status"] == "ALMOST_OPTIMAL":
        row["qo_status"] = again["qo_status"]
    row["diff"] = max(row["diff"], again["diff"])
    row["qdiff"] = max(row["qdiff"], again["qdiff"])


def fastest(row, solver):
    """The row's fastest round for a solver (ours: with its time per iteration)."""
    return min(row["rounds"], key=lambda r: r[solver])


def run_class(shape, k, args):
    rows, problems = [], []
    skipped = 0
    j = 0
    warm_rows = []
    while len(rows) < args.instances:
        p = make(shape, k, j, args.norm, args.relaxation)
        j += 1
        cl, t_cl = best_of(lambda: peer_once(S.solve_clarabel, p), args.repeat)
        if cl["status"] != "OPTIMAL":
            skipped += 1
            if skipped > 5 * args.instances:
                raise RuntimeError(f"{shape} k={k}: too many non-optimal nodes")
            continue
        rows.append(time_instance(p, args, cl, t_cl))
        problems.append(p)
        if args.warm:
            child = S.child_node(p, upper=bool(j % 2))
            cold, warm = warm_pair(p, child)
            ref = S.solve_clarabel(child)
            ok = cold["status"] == warm["status"] == ref["status"] and (
                ref["status"] != "OPTIMAL" or max(rel_diff(cold["primal_objective"], ref["obj"]),
                                                  rel_diff(warm["primal_objective"], ref["obj"])) <= REL)
            warm_rows.append(dict(cold_t=cold["time_total"], warm_t=warm["time_total"],
                                  cold_it=cold["iterations"], warm_it=warm["iterations"], agree=ok,
                                  status=ref["status"]))
    return dict(shape=shape, k=k, rows=rows, problems=problems, skipped=skipped, warm_rows=warm_rows)


def summarise(run):
    shape, k, rows, skipped, warm_rows = run["shape"], run["k"], run["rows"], run["skipped"], run["warm_rows"]
    agree = [r["ours_status"] == "OPTIMAL" and r["diff"] <= REL for r in rows]
    ours_med = median([fastest(r, "ours")["ours"] for r in rows])
    cl_med = median([fastest(r, "cl")["cl"] for r in rows])
    qo_med = median([fastest(r, "qo")["qo"] for r in rows])
    cls = {
        "shape": shape, "k": k, "instances": len(rows),
        "ours_median_s": ours_med, "clarabel_median_s": cl_med, "qoco_median_s": qo_med,
        "ratio_clarabel": cl_med / ours_med, "ratio_qoco": qo_med / ours_med,
        "ours_iters_median": median([r["ours_it"] for r in rows]),
        "clarabel_iters_median": median([r["cl_it"] for r in rows]),
        "max_rel_obj_diff": float(max(r["diff"] for r in rows)),
        "all_agree": bool(all(agree)),
        "ours_per_iter_median_s": median([fastest(r, "ours")["ours_per_it"] for r in rows]),
        "ratio_clarabel_per_round": [median([r["rounds"][i]["cl"] for r in rows]) /
                                     median([r["rounds"][i]["ours"] for r in rows])
                                     for i in range(len(rows[0]["rounds"]))],
    }
    extra = dict(skipped=skipped, qoco_iters_median=median([r["qo_it"] for r in rows]),
                 qoco_disagree=sum(1 for r in rows if not r["qdiff"] <= REL),
                 qoco_inaccurate=sum(1 for r in rows if r["qo_status"] == "ALMOST_OPTIMAL"),
                 bad=[r["name"] + f" ({r['ours_status']}, diff {r['diff']:.1e})"
                      for r, a in zip(rows, agree) if not a])
    warm = None
    if warm_rows:
        warm = {"shape": shape, "k": k, "instances": len(warm_rows),
                "cold_median_s": median([w["cold_t"] for w in warm_rows]),
                "warm_median_s": median([w["warm_t"] for w in warm_rows]),
                "cold_iters_median": median([w["cold_it"] for w in warm_rows]),
                "warm_iters_median": median([w["warm_it"] for w in warm_rows]),
                "children_infeasible": sum(1 for w in warm_rows if w["status"] != "OPTIMAL"),
                "all_agree": bool(all(w["agree"] for w in warm_rows))}
        warm["speedup"] = warm["cold_median_s"] / warm["warm_median_s"]
        warm["_raw"] = warm_rows
    return cls, extra, warm


def ms(x):
    return f"{1e3 * x:8.3f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--instances", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--norm", default="L2_L2", choices=S.NORMS)
    ap.add_argument("--relaxation", default="envelope", choices=S.RELAXATIONS)
    ap.add_argument("--no-warm", dest="warm", action="store_false")
    ap.add_argument("--only", default=None, help="comma list like triangulation:2,resection:300")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()

    classes = CLASSES
    if args.only:
        want = {(s, int(k)) for s, k in (x.split(":") for x in args.only.split(","))}
        classes = [c for c in CLASSES if c in want]

    t0 = time.time()
    runs = []
    for shape, k in classes:
        runs.append(run_class(shape, k, args))
        print(f"  {shape} k={k}: done ({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
    for rnd in range(2, args.rounds + 1):
        for run in runs:
            for row, p in zip(run["rows"], run["problems"]):
                retime(row, p, args)
        print(f"  round {rnd}: done ({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
    results, extras, warms = [], [], []
    for run in runs:
        cls, extra, warm = summarise(run)
        results.append(cls)
        extras.append(extra)
        if warm:
            warms.append(warm)

    # ----- table -----
    print(f"\nSOCP benchmark — node relaxations ({args.norm}, {args.relaxation}), "
          f"per instance the fastest of {args.rounds} rounds of best-of-{args.repeat}, "
          f"solver clocks with setup, ms")
    hdr = (f"{'shape':13s} {'k':>4s} {'n':>3s} {'ours':>8s} {'clarabel':>8s} {'qoco':>8s} "
           f"{'×clar':>6s} {'×qoco':>6s} {'it':>4s} {'it_cl':>5s} {'it_qo':>5s} {'µs/it':>7s} "
           f"{'maxdiff':>8s} {'agree':>5s} {'skip':>4s}")
    print(hdr)
    print("-" * len(hdr))
    for c, e in zip(results, extras):
        print(f"{c['shape']:13s} {c['k']:4d} {c['instances']:3d} {ms(c['ours_median_s'])} "
              f"{ms(c['clarabel_median_s'])} {ms(c['qoco_median_s'])} {c['ratio_clarabel']:6.2f} "
              f"{c['ratio_qoco']:6.2f} {c['ours_iters_median']:4.0f} {c['clarabel_iters_median']:5.0f} "
              f"{e['qoco_iters_median']:5.0f} {1e6 * c['ours_per_iter_median_s']:7.1f} "
              f"{c['max_rel_obj_diff']:8.1e} {str(c['all_agree']):>5s} {e['skipped']:4d}")
        if len(c["ratio_clarabel_per_round"]) > 1:
            rounds = " ".join(f"{x:.2f}" for x in c["ratio_clarabel_per_round"])
            print(f"    ×clar of each round alone: {rounds}")
        for b in e["bad"]:
            print(f"    disagrees: {b}")
        if e["qoco_disagree"]:
            print(f"    QOCO's objective disagreed with Clarabel's on {e['qoco_disagree']} instance(s)")
        if e["qoco_inaccurate"]:
            print(f"    QOCO reported SOLVED_INACCURATE on {e['qoco_inaccurate']} instance(s) (objective agreed)")
    by = {(c["shape"], c["k"]): c for c in results}
    ratio = None
    if ("resection", 300) in by and ("resection", 6) in by:
        ratio = by[("resection", 300)]["ours_per_iter_median_s"] / by[("resection", 6)]["ours_per_iter_median_s"]
        print(f"\nper-iteration time, resection k=300 / k=6: {ratio:.1f}× (issue 2: ≤ 60×)")

    warm_out = {}
    if warms:
        print("\nwarm start — child node (one denominator interval bisected) on the parent's Solver, "
              "time_total (no setup), ms")
        print(f"{'shape':13s} {'k':>4s} {'n':>3s} {'cold':>8s} {'warm':>8s} {'speedup':>7s} "
              f"{'it_cold':>7s} {'it_warm':>7s} {'infeas':>6s} {'agree':>5s}")
        for w in warms:
            print(f"{w['shape']:13s} {w['k']:4d} {w['instances']:3d} {ms(w['cold_median_s'])} "
                  f"{ms(w['warm_median_s'])} {w['speedup']:7.2f} {w['cold_iters_median']:7.1f} "
                  f"{w['warm_iters_median']:7.1f} {w['children_infeasible']:6d} {str(w['all_agree']):>5s}")
        raw = [r for w in warms for r in w["_raw"]]
        tot = {"instances": len(raw),
               "cold_median_s": median([r["cold_t"] for r in raw]),
               "warm_median_s": median([r["warm_t"] for r in raw]),
               "cold_iters_median": median([r["cold_it"] for r in raw]),
               "warm_iters_median": median([r["warm_it"] for r in raw]),
               "cold_iters_mean": float(np.mean([r["cold_it"] for r in raw])),
               "warm_iters_mean": float(np.mean([r["warm_it"] for r in raw])),
               "all_agree": bool(all(r["agree"] for r in raw))}
        print(f"{'all':13s} {'':4s} {tot['instances']:3d} {ms(tot['cold_median_s'])} {ms(tot['warm_median_s'])} "
              f"{tot['cold_median_s'] / tot['warm_median_s']:7.2f} {tot['cold_iters_median']:7.1f} "
              f"{tot['warm_iters_median']:7.1f} {'':6s} {str(tot['all_agree']):>5s}")
        for w in warms:
            del w["_raw"]
        warm_out = {"perturbation": "child node: widest branching denominator interval bisected, "
                                    "box re-propagated, u_i = UB*U_i; update_c/h/g_values/bounds",
                    "timer": "time_total (setup reused)", "classes": warms, "all": tot}
    print(f"\ntotal {time.time() - t0:.0f} s")

    out = pathlib.Path(args.out) if args.out else \
        pathlib.Path(os.environ.get("GLOBALOPT_BENCH_DIR", ROOT / "build/bench")) / "socp.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    timing = {"repeat": args.repeat, "rounds": args.rounds}
    out.write_text(json.dumps({"timing": timing, "classes": results, "warm": warm_out}, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
