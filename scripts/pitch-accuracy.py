#!/usr/bin/python3
"""The issue-14 accuracy benchmark of the firmware's estimators with pitch on the truck plant, and
writes it into docs/results.md (block `pitch-accuracy`).

Usage: scripts/pitch-accuracy.py [--build DIR] [--doc FILE] [--jobs N] [--keep DIR]

Every run is wheelload-sim --estimator ecu (the firmware, EcuApp<float> behind the in-memory CAN
bus, on the truck plant and the truck's own sensor set) with scenario field
observer.ecu_estimator naming the estimator:
  pitch-ekf   the steady-state EKF on the 12-dof model with pitch (the firmware's default)
  pitch-smo   the sliding-mode correction on the same model
  seed-8dof   the seed's observer (one comparison run)
and, for the seed's error figures (the firmware flags that observer's loads invalid on this plant),
one run of the seed's observer alone (--estimator observer: no integrity monitor, the seed's
legacy measurement).
Matrix (issue 14, "Targets"): ISO 8608 classes A..D at 40, 60, 80, 100 km/h x {straight; double
lane change 2 m/s^2 from 2 s (3 s per change, 2 s apart); steady turn ramped from 2 s to 3 m/s^2
over 2 s; a 3 m/s^2 brake from 5 s to 20 % of the start speed} x {pitch-ekf, pitch-smo}, plus class
E at 40 and 80 km/h (straight, lane change), plus class C at 80 km/h lane change with every
vehicle parameter off by up to +-10 % (vehicle seeds 1..5, pitch-ekf) and the seed's observer on
that drive without parameter error. Realistic sensor noise (noise seed 1), road seed 1, 12 s runs,
statistics from 1.5 s: every figure is reproducible bit for bit.

Scores come from summary.json (harness::Scorer: every 100 Hz output row with valid loads from
1.5 s on). The error in % of the standard deviation of each wheel's dynamic load (issue 14) comes
from timeseries.csv over the same rows; the script checks that those rows reproduce summary.json's
RMS error in % of the static load (to 0.01 percentage points) before it trusts them.
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(HERE, "lib"))
from results_block import replace_block  # noqa: E402

DURATION_S = 12.0
METRICS_START_S = 1.5
CLASSES = ["A", "B", "C", "D"]
SPEEDS_KMH = [40, 60, 80, 100]
ROUGH_CLASS, ROUGH_SPEEDS_KMH = "E", [40, 80]
ESTIMATORS = ["pitch-ekf", "pitch-smo"]
DEFAULT_ESTIMATOR = "pitch-ekf"
# The seed's observer alone, in double, outside the firmware (wheelload-sim --estimator observer).
SEED_ALONE = "seed-8dof-alone"
LANE_CHANGE = {"type": "double_lane_change", "start_s": 2.0, "period_s": 3.0, "gap_s": 2.0, "peak_mps2": 2.0}
STEADY_TURN = {"type": "steady_turn", "start_s": 2.0, "ramp_s": 2.0, "peak_mps2": 3.0}
BRAKE_START_S, BRAKE_MPS2, BRAKE_FLOOR = 5.0, 3.0, 0.20  # floor: share of the start speed
MANOEUVRES = ["straight", "lane change", "steady turn", "brake"]
ROUGH_MANOEUVRES = ["straight", "lane change"]
PARAM_ERROR_PCT, PARAM_SEEDS = 10.0, [1, 2, 3, 4, 5]
PARAM_CELL = ("C", 80, "lane change")
# Issue 14's targets (goals): every wheel's RMS error in % of its static load, whole-vehicle LTR RMS.
WHEEL_TARGET_PCT, WHEEL_GOAL_PCT, ROUGH_WHEEL_TARGET_PCT = 2.0, 1.0, 5.0
LTR_TARGET, LTR_GOAL = 0.02, 0.01
PARAM_TARGET_PCT = 4.0
AXLES = ("front", "rear", "trailer")


def brake_profile(kmh):
    """Constant to BRAKE_START_S, then down at BRAKE_MPS2 to BRAKE_FLOOR of the start speed, then
    constant (the sim holds the last point's speed)."""
    end_s = BRAKE_START_S + (1.0 - BRAKE_FLOOR) * kmh / 3.6 / BRAKE_MPS2
    return {"profile": [{"t_s": 0.0, "kmh": kmh}, {"t_s": BRAKE_START_S, "kmh": kmh},
                        {"t_s": end_s, "kmh": BRAKE_FLOOR * kmh}]}


def scenario(cls, kmh, manoeuvre, estimator, param_seed=None):
    name = "pitch-accuracy-{}-{}kmh-{}-{}".format(cls, kmh, manoeuvre.replace(" ", "-"), estimator)
    s = {
        "duration_s": DURATION_S,
        "plant": "truck",
        "seed": 1,
        "speed": brake_profile(kmh) if manoeuvre == "brake" else {"kmh": kmh},
        "manoeuvre": {"straight": {"type": "straight"}, "lane change": LANE_CHANGE, "steady turn": STEADY_TURN,
                      "brake": {"type": "straight"}}[manoeuvre],
        "road": {"type": "iso8608", "class": cls, "seed": 1},
        "sensors": {"noise": True, "noise_scale": 1.0},
        "observer": {} if estimator == SEED_ALONE else {"ecu_estimator": estimator},
        "output": {"rate_hz": 100, "metrics_start_s": METRICS_START_S},
    }
    if param_seed is not None:
        name += "-params{:g}-seed{}".format(PARAM_ERROR_PCT, param_seed)
        s["vehicle"] = {"parameter_error_pct": PARAM_ERROR_PCT, "seed": param_seed}
    s["name"] = name
    return s


def worst_per_axle(names, values):
    """The worse of left and right of each axle group, front / drive / semitrailer, by wheel name."""
    v = dict(zip(names, values))
    return [max(v[a + "_left"], v[a + "_right"]) for a in AXLES]


def std_scores(ts_path, summary):
    """Per wheel, over the scored rows of timeseries.csv (valid loads, t >= metrics_start_s): the
    RMS error in % of the static load (to check against summary.json), in % of the standard
    deviation of the true load, and that standard deviation in % of the static load."""
    static_N = summary["static_load_N"]
    pairs = []
    with open(ts_path, newline="") as f:
        for r in csv.DictReader(f):
            if float(r["t_s"]) < summary["metrics_start_s"] - 1e-9 or r["est_load1_N"] == "":
                continue
            pairs.append(([float(r["est_load{}_N".format(i)]) for i in range(1, 7)],
                          [float(r["true_load{}_N".format(i)]) for i in range(1, 7)]))
    n = len(pairs)
    if n != summary["scored_samples"]:
        raise RuntimeError("timeseries.csv has {} scored rows, summary.json scored {}".format(n, summary["scored_samples"]))
    out = {"rms_pct_static": [], "rms_pct_std": [], "std_pct_static": []}
    for i in range(6):
        err_N = math.sqrt(sum((e[i] - t[i]) ** 2 for e, t in pairs) / n)
        mean_N = sum(t[i] for _, t in pairs) / n
        std_N = math.sqrt(sum((t[i] - mean_N) ** 2 for _, t in pairs) / n)
        out["rms_pct_static"].append(100.0 * err_N / static_N[i])
        out["rms_pct_std"].append(100.0 * err_N / std_N)
        out["std_pct_static"].append(100.0 * std_N / static_N[i])
    for mine, theirs in zip(out["rms_pct_static"], summary["wheel_load_rms_error_pct"]):
        if abs(mine - theirs) > 0.01:
            raise RuntimeError("timeseries.csv gives {:.4f} % where summary.json scored {:.4f} %".format(mine, theirs))
    return out


def run_cell(sim, scen, keep):
    """One wheelload-sim run; its figures. Raises RuntimeError naming the run on any failure."""
    with tempfile.TemporaryDirectory(prefix="wl-pitch-accuracy-") as tmp:
        d = os.path.join(keep, scen["name"]) if keep else tmp
        os.makedirs(d, exist_ok=True)
        path = os.path.join(d, "scenario-in.json")
        with open(path, "w") as f:
            json.dump(scen, f, indent=1)
        out = os.path.join(d, "out")
        tool = "observer" if scen["observer"] == {} else "ecu"
        done = subprocess.run([sim, "--scenario", path, "--out", out, "--estimator", tool, "--quiet"],
                              capture_output=True, text=True)
        if done.returncode != 0:
            last = (done.stderr.strip().splitlines() or ["(no message)"])[-1]
            raise RuntimeError("wheelload-sim failed (exit {}): {}".format(done.returncode, last))
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        # A run whose estimator never gave valid loads after metrics_start_s has no error to score
        # (summary.json: nulls); the tables say so and count it as a miss.
        scored = s["scored_samples"] > 0
        # The observer alone is scored at its own rate (every step), not on the 100 Hz rows, and
        # needs no std figures: only the firmware runs are joined with their timeseries.
        sc = std_scores(os.path.join(out, "timeseries.csv"), s) if scored and tool == "ecu" else None
    names = s["wheel_names"]
    if not scored:
        return {"wheel_pct": None, "axle": None, "ltr": None, "avail": s["estimate_availability"],
                "first_s": s["first_estimate_s"], "cover_min": None, "std_axle": None, "dyn_axle": None,
                "estimator_name": s["estimator"]}
    return {
        "wheel_pct": s["wheel_load_rms_error_pct"],
        "axle": worst_per_axle(names, s["wheel_load_rms_error_pct"]),
        "ltr": s["ltr_rms_error"],
        "avail": s["estimate_availability"],
        "first_s": s["first_estimate_s"],
        "cover_min": s["load_sigma_coverage_min"],
        "std_axle": worst_per_axle(names, sc["rms_pct_std"]) if sc else None,
        "dyn_axle": worst_per_axle(names, sc["std_pct_static"]) if sc else None,
        "estimator_name": s["estimator"],
    }


def fmt_num(v):
    return "{:.2f}".format(v) if v < 10 else "{:.1f}".format(v) if v < 100 else "{:.0f}".format(v)


def fmt_axle(a):
    return " / ".join(fmt_num(v) for v in a)


def fmt_share(x):
    return "{:.1f} %".format(100.0 * x) if x < 0.9995 else "100 %"


def worst_wheel(m):
    """The cell's worst wheel's RMS error in % of static; infinite for a run without valid loads."""
    return max(m["wheel_pct"]) if m["wheel_pct"] is not None else math.inf


def ltr_of(m):
    return m["ltr"] if m["ltr"] is not None else math.inf


def cover_of(m):
    return m["cover_min"] if m["cover_min"] is not None else math.inf


def fmt_cell(m, value_key="axle"):
    if m["wheel_pct"] is None:
        return "no valid loads (valid {})".format(fmt_share(m["avail"]))
    # The scores cover the valid rows only: a cell that was not valid throughout says how much was.
    valid = "" if m["avail"] >= 0.9995 else ", valid {}".format(fmt_share(m["avail"]))
    return "{} ({:.4f}{})".format(fmt_axle(m[value_key]), m["ltr"], valid)


def wheel_target(cls):
    return ROUGH_WHEEL_TARGET_PCT if cls == ROUGH_CLASS else WHEEL_TARGET_PCT


def meets(cls, m):
    return worst_wheel(m) <= wheel_target(cls) and ltr_of(m) <= LTR_TARGET


def meets_goal(cls, m):
    return cls != ROUGH_CLASS and worst_wheel(m) <= WHEEL_GOAL_PCT and ltr_of(m) <= LTR_GOAL


def cell_label(cls, kmh, man):
    return "{} {} km/h {}".format(cls, kmh, man)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "results.md"))
    ap.add_argument("--jobs", type=int, default=2, help="parallel wheelload-sim runs (default 2)")
    ap.add_argument("--keep", help="keep every run's files in this folder (created; must not exist)")
    args = ap.parse_args()
    if args.jobs < 1:
        sys.exit("pitch-accuracy: --jobs {}: must be 1 or more".format(args.jobs))
    sim = os.path.join(args.build, "bin", "wheelload-sim")
    if not os.access(sim, os.X_OK):
        sys.exit("pitch-accuracy: {} is missing: build the target wheelload-sim first".format(sim))
    if args.keep:
        if os.path.exists(args.keep):
            sys.exit("pitch-accuracy: --keep {}: exists already".format(args.keep))
        os.makedirs(args.keep)
    started = time.time()

    # key: (estimator, class, km/h, manoeuvre, vehicle seed or None)
    jobs = []
    for est in ESTIMATORS:
        for cls in CLASSES:
            for kmh in SPEEDS_KMH:
                for man in MANOEUVRES:
                    jobs.append((est, cls, kmh, man, None))
        for kmh in ROUGH_SPEEDS_KMH:
            for man in ROUGH_MANOEUVRES:
                jobs.append((est, ROUGH_CLASS, kmh, man, None))
    pc, pk, pm = PARAM_CELL
    for seed in PARAM_SEEDS:
        jobs.append((DEFAULT_ESTIMATOR, pc, pk, pm, seed))
    jobs.append(("seed-8dof", pc, pk, pm, None))
    jobs.append((SEED_ALONE, pc, pk, pm, None))

    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run_cell, sim, scenario(k[1], k[2], k[3], k[0], k[4]), args.keep): k for k in jobs}
        for n, fut in enumerate(concurrent.futures.as_completed(futures), 1):
            k = futures[fut]
            try:
                results[k] = fut.result()
            except (RuntimeError, OSError, ValueError, KeyError) as e:
                for f in futures:
                    f.cancel()
                sys.exit("pitch-accuracy: {} ({}{}): {}".format(
                    cell_label(k[1], k[2], k[3]), k[0], "" if k[4] is None else ", vehicle seed {}".format(k[4]), e))
            if n % 10 == 0 or n == len(jobs):
                print("pitch-accuracy: {}/{} runs ({:.0f} s)".format(n, len(jobs), time.time() - started),
                      file=sys.stderr, flush=True)
    elapsed = time.time() - started

    def r(est, cls, kmh, man, seed=None):
        return results[(est, cls, kmh, man, seed)]

    rows = [(cls, kmh) for cls in CLASSES for kmh in SPEEDS_KMH] + [(ROUGH_CLASS, kmh) for kmh in ROUGH_SPEEDS_KMH]

    def cells_of(est):
        return [(cls, kmh, man) for cls, kmh in rows
                for man in (ROUGH_MANOEUVRES if cls == ROUGH_CLASS else MANOEUVRES)]

    L = ["<!-- BEGIN pitch-accuracy (generated by scripts/pitch-accuracy.py; do not edit) -->",
         "### The accuracy benchmark of the estimators with pitch (issue 14, \"Targets\")", ""]
    L.append("Each cell: one {:.0f} s wheelload-sim run of the firmware (`--estimator ecu`: EcuApp<float> behind the"
             " in-memory CAN bus) on the truck plant, fed the truck's own sensors (ride heights, IMUs), with"
             " `observer.ecu_estimator` naming the estimator: **pitch-ekf** (the steady-state EKF on the 12-dof"
             " model with pitch, the firmware's default) or **pitch-smo** (the sliding-mode correction on the same"
             " model). ISO 8608 road (seed 1), realistic sensor noise (the datasheet sigmas, noise seed 1);"
             " statistics from {:g} s (summary.json, harness::Scorer: every 100 Hz row with valid loads). Manoeuvres:"
             " straight at constant speed; double lane change from 2 s (3 s per change, 2 s apart, peak 2 m/s^2);"
             " steady turn ramped from 2 s to 3 m/s^2 over 2 s; brake: straight, the start speed to {:g} s, then"
             " {:g} m/s^2 down to {:.0f} % of the start speed, then constant (at 100 km/h the brake lasts past the"
             " run's end, to 12.4 s).".format(DURATION_S, METRICS_START_S, BRAKE_START_S, BRAKE_MPS2,
                                              100 * BRAKE_FLOOR))
    L.append("")
    L.append("Each cell gives the RMS wheel-load error in % of the wheel's static load, the worse wheel of each"
             " axle group, front / drive / semitrailer, and in brackets the whole-vehicle LTR's RMS error; \"valid N %\":"
             " the firmware flagged its loads valid (LoadsValid) in only that share of the rows from {:g} s, and the"
             " cell's errors cover those rows only (the rows it flagged invalid are not scored).".format(METRICS_START_S) +
             " **Bold**: the cell misses issue 14's target (every wheel <= {:g} % and LTR <= {:g}; class {}: every"
             " wheel <= {:g} %, LTR <= {:g}, the LTR target kept as the issue gives none of its own).".format(
                 WHEEL_TARGET_PCT, LTR_TARGET, ROUGH_CLASS, ROUGH_WHEEL_TARGET_PCT, LTR_TARGET))
    L.append("")

    summary_lines = []
    for est in ESTIMATORS:
        L.append("**{}**{}".format(est, " (the default)" if est == DEFAULT_ESTIMATOR else ""))
        L.append("")
        L.append("| class, speed | " + " | ".join(MANOEUVRES) + " |")
        L.append("|---|" + "---|" * len(MANOEUVRES))
        for cls, kmh in rows:
            cells = []
            for man in MANOEUVRES:
                if cls == ROUGH_CLASS and man not in ROUGH_MANOEUVRES:
                    cells.append("-")
                    continue
                m = r(est, cls, kmh, man)
                text = fmt_cell(m)
                cells.append(text if meets(cls, m) else "**" + text + "**")
            L.append("| {} {} km/h | {} |".format(cls, kmh, " | ".join(cells)))
        L.append("")
        cs = cells_of(est)
        ad = [c for c in cs if c[0] != ROUGH_CLASS]
        rough = [c for c in cs if c[0] == ROUGH_CLASS]
        m_of = {c: r(est, *c) for c in cs}
        scored = [c for c in cs if m_of[c]["wheel_pct"] is not None]
        unscored = [c for c in cs if m_of[c]["wheel_pct"] is None]
        ad_scored = [c for c in ad if c in scored]
        rough_scored = [c for c in rough if c in scored]
        ok_ad = [c for c in ad if meets(c[0], m_of[c])]
        ok_e = [c for c in rough if meets(c[0], m_of[c])]
        goal = [c for c in ad if meets_goal(c[0], m_of[c])]
        wheel_ok = [c for c in ad if worst_wheel(m_of[c]) <= WHEEL_TARGET_PCT]
        ltr_ok = [c for c in ad if ltr_of(m_of[c]) <= LTR_TARGET]
        parts = ["{}: **{} of {}** class A-D cells meet the target (every wheel <= {:g} % and LTR <= {:g}; every wheel"
                 " alone: {} of {}, LTR alone: {} of {}), {} of {} the goal (<= {:g} %, <= {:g}); class {}: {} of {}"
                 " cells meet <= {:g} %.".format(
                     est, len(ok_ad), len(ad), WHEEL_TARGET_PCT, LTR_TARGET, len(wheel_ok), len(ad), len(ltr_ok),
                     len(ad), len(goal), len(ad), WHEEL_GOAL_PCT, LTR_GOAL, ROUGH_CLASS, len(ok_e), len(rough),
                     ROUGH_WHEEL_TARGET_PCT)]
        if ad_scored:
            worst = max(ad_scored, key=lambda c: worst_wheel(m_of[c]))
            best = min(ad_scored, key=lambda c: worst_wheel(m_of[c]))
            worst_ltr = max(ad_scored, key=lambda c: ltr_of(m_of[c]))
            parts.append("Worst A-D cell: {} ({} % F / D / T, worst wheel {:.2f} %); best: {} (worst wheel {:.2f} %);"
                         " worst LTR: {} ({:.4f}).".format(
                             cell_label(*worst), fmt_axle(m_of[worst]["axle"]), worst_wheel(m_of[worst]),
                             cell_label(*best), worst_wheel(m_of[best]), cell_label(*worst_ltr),
                             ltr_of(m_of[worst_ltr])))
        if rough_scored:
            worst_e = max(rough_scored, key=lambda c: worst_wheel(m_of[c]))
            parts.append("Worst class {} cell with valid loads: {} (worst wheel {:.2f} %).".format(
                ROUGH_CLASS, cell_label(*worst_e), worst_wheel(m_of[worst_e])))
        if unscored:
            parts.append("**No valid loads at all** after {:g} s in {} cell(s): {}.".format(
                METRICS_START_S, len(unscored), ", ".join(cell_label(*c) for c in unscored)))
        avail = min(cs, key=lambda c: m_of[c]["avail"])
        avail_ad = min(ad, key=lambda c: m_of[c]["avail"])
        below = [c for c in ad if m_of[c]["avail"] < 0.99]
        never = [c for c in cs if m_of[c]["first_s"] is None]
        parts.append("Valid loads (estimate_availability, share of the rows from {:g} s): min over the A-D cells {} ({}),"
                     " below issue 14's 99 % in **{} of {}** A-D cells; min over all cells {} ({}).".format(
                         METRICS_START_S, fmt_share(m_of[avail_ad]["avail"]), cell_label(*avail_ad), len(below),
                         len(ad), fmt_share(m_of[avail]["avail"]), cell_label(*avail)))
        started_cells = [c for c in cs if m_of[c]["first_s"] is not None]
        if started_cells:
            first = max(started_cells, key=lambda c: m_of[c]["first_s"])
            parts.append("First valid loads at {:.2f} s at the latest ({}{}).".format(
                m_of[first]["first_s"], cell_label(*first), "; never in {} cell(s)".format(len(never)) if never else ""))
        if scored:
            cover = min(scored, key=lambda c: cover_of(m_of[c]))
            low = [c for c in scored if cover_of(m_of[c]) < 0.90]
            parts.append("Band coverage (share of valid instants with |error| <= 2 sigma, the cell's worst wheel) min"
                         " over the cells with valid loads: {} ({}); below issue 14's 90 % in {} of {}.".format(
                             fmt_share(m_of[cover]["cover_min"]), cell_label(*cover), len(low), len(scored)))
            if ad_scored:
                cover_ad = min(ad_scored, key=lambda c: cover_of(m_of[c]))
                low_ad = [c for c in ad_scored if cover_of(m_of[c]) < 0.90]
                parts.append("Over the A-D cells: min {} ({}), below 90 % in {} of {}{}.".format(
                    fmt_share(m_of[cover_ad]["cover_min"]), cell_label(*cover_ad), len(low_ad), len(ad_scored),
                    "" if not low_ad else " ({})".format(", ".join(cell_label(*c) for c in low_ad))))
        line = " ".join(parts)
        summary_lines.append(line)
        L.append(line)
        L.append("")

    both = [c for c in cells_of(ESTIMATORS[0])
            if r("pitch-ekf", *c)["wheel_pct"] is not None and r("pitch-smo", *c)["wheel_pct"] is not None]
    ekf_better = sum(1 for c in both if worst_wheel(r("pitch-ekf", *c)) < worst_wheel(r("pitch-smo", *c)))
    ekf_ltr_better = sum(1 for c in both if ltr_of(r("pitch-ekf", *c)) < ltr_of(r("pitch-smo", *c)))
    L.append("pitch-ekf against pitch-smo, cell by cell (the {} cells where both gave valid loads): the EKF's worst"
             " wheel is lower in {}, its LTR error in {}.".format(len(both), ekf_better, ekf_ltr_better))
    L.append("")

    # ---- the error in % of the dynamic load's standard deviation, default estimator
    L.append("**Error in % of the dynamic load's standard deviation, {} (the default)**: each wheel's RMS error"
             " divided by the standard deviation of its true load over the same scored rows (timeseries.csv, checked"
             " to reproduce summary.json's RMS error in % of static), the worse wheel of each axle group F / D / T;"
             " 100 % is an estimate no better than the wheel's mean load. In brackets: that standard deviation in % of"
             " the static load (the dynamic part the estimator has to find).".format(DEFAULT_ESTIMATOR))
    L.append("")
    L.append("| class, speed | " + " | ".join(MANOEUVRES) + " |")
    L.append("|---|" + "---|" * len(MANOEUVRES))
    for cls, kmh in rows:
        cells = []
        for man in MANOEUVRES:
            if cls == ROUGH_CLASS and man not in ROUGH_MANOEUVRES:
                cells.append("-")
                continue
            m = r(DEFAULT_ESTIMATOR, cls, kmh, man)
            cells.append("no valid loads" if m["std_axle"] is None else
                         "{} ({})".format(fmt_axle(m["std_axle"]), fmt_axle(m["dyn_axle"])))
        L.append("| {} {} km/h | {} |".format(cls, kmh, " | ".join(cells)))
    L.append("")
    cs = [c for c in cells_of(DEFAULT_ESTIMATOR) if r(DEFAULT_ESTIMATOR, *c)["std_axle"] is not None]
    std_all = [v for c in cs for v in r(DEFAULT_ESTIMATOR, *c)["std_axle"]]
    std_worst = max(cs, key=lambda c: max(r(DEFAULT_ESTIMATOR, *c)["std_axle"]))
    std_best = min(cs, key=lambda c: max(r(DEFAULT_ESTIMATOR, *c)["std_axle"]))
    std_line = ("{}: the worst axle group's error is {:.0f} % to {:.0f} % of its wheel's dynamic-load std over the"
                " cells with valid loads (best cell {}, worst {}); median over all cells and groups {:.0f} %.").format(
        DEFAULT_ESTIMATOR, max(r(DEFAULT_ESTIMATOR, *std_best)["std_axle"]),
        max(r(DEFAULT_ESTIMATOR, *std_worst)["std_axle"]), cell_label(*std_best), cell_label(*std_worst),
        sorted(std_all)[len(std_all) // 2])
    summary_lines.append(std_line)
    L.append(std_line)
    L.append("")

    # ---- parameter error and the seed's observer
    L.append("**Vehicle parameters off by up to +-{:g} %** (`\"vehicle\": {{\"parameter_error_pct\": {:g}, \"seed\": N}}`:"
             " each plant parameter by its own factor, the estimator keeps the nominal description), {}, {}; the"
             " target is every wheel <= {:g} %. The last rows: the same drive without parameter error, the seed's"
             " 8-dof observer in the firmware (`seed-8dof`: the integrity monitor flags its loads invalid on this"
             " plant, so it has nothing to score) and the same observer alone, outside the firmware, on the seed's"
             " legacy measurement (its error when nothing flags it).".format(
                 PARAM_ERROR_PCT, PARAM_ERROR_PCT, DEFAULT_ESTIMATOR, cell_label(*PARAM_CELL), PARAM_TARGET_PCT))
    L.append("")
    L.append("| run | load error % F / D / T | worst wheel % | LTR RMS | valid loads | band coverage min | meets <= {:g} % |".format(
        PARAM_TARGET_PCT))
    L.append("|---|---|---|---|---|---|---|")
    pr = [r(DEFAULT_ESTIMATOR, pc, pk, pm, seed) for seed in PARAM_SEEDS]

    def param_row(label, m, verdict):
        if m["wheel_pct"] is None:
            return "| {} | no valid loads | - | - | {} | - | {} |".format(label, fmt_share(m["avail"]), verdict)
        return "| {} | {} | {:.2f} | {:.4f} | {} | {} | {} |".format(
            label, fmt_axle(m["axle"]), worst_wheel(m), m["ltr"], fmt_share(m["avail"]),
            "-" if m["cover_min"] is None else fmt_share(m["cover_min"]), verdict)

    for seed, m in zip(PARAM_SEEDS, pr):
        L.append(param_row("vehicle seed {}".format(seed), m,
                           "yes" if worst_wheel(m) <= PARAM_TARGET_PCT else "**no**"))
    ps = [m for m in pr if m["wheel_pct"] is not None]
    n_param_ok = sum(1 for m in pr if worst_wheel(m) <= PARAM_TARGET_PCT)
    if ps:
        mean_axle = [sum(m["axle"][i] for m in ps) / len(ps) for i in range(3)]
        worst_axle = [max(m["axle"][i] for m in ps) for i in range(3)]
        mean_worst = sum(worst_wheel(m) for m in ps) / len(ps)
        worst_worst = max(worst_wheel(m) for m in ps)
        mean_ltr, worst_ltr = sum(m["ltr"] for m in ps) / len(ps), max(m["ltr"] for m in ps)
        of = "" if len(ps) == len(pr) else " with valid loads"
        L.append("| mean of the {} seeds{} | {} | {:.2f} | {:.4f} | | | {} |".format(
            len(ps), of, fmt_axle(mean_axle), mean_worst, mean_ltr, "yes" if mean_worst <= PARAM_TARGET_PCT else "**no**"))
        L.append("| worst of the {} seeds{} | {} | {:.2f} | {:.4f} | | | {} |".format(
            len(ps), of, fmt_axle(worst_axle), worst_worst, worst_ltr,
            "yes" if worst_worst <= PARAM_TARGET_PCT and len(ps) == len(pr) else "**no**"))
    L.append(param_row("{}, no parameter error".format(DEFAULT_ESTIMATOR), r(DEFAULT_ESTIMATOR, pc, pk, pm), "-"))
    L.append(param_row("seed-8dof (the seed's observer in the firmware), no parameter error", r("seed-8dof", pc, pk, pm), "-"))
    L.append(param_row("the seed's observer alone (`--estimator observer`, no integrity monitor), no parameter error",
                       r(SEED_ALONE, pc, pk, pm), "-"))
    L.append("")
    param_line = "Parameters off by up to +-{:g} %: {} of {} seeds meet <= {:g} %".format(
        PARAM_ERROR_PCT, n_param_ok, len(pr), PARAM_TARGET_PCT)
    if ps:
        param_line += ("; worst wheel mean {:.2f} %, worst {:.2f} % (F / D / T mean {}, worst {}); LTR RMS mean {:.4f},"
                       " worst {:.4f}").format(mean_worst, worst_worst, fmt_axle(mean_axle), fmt_axle(worst_axle),
                                               mean_ltr, worst_ltr)
    if len(ps) < len(pr):
        param_line += "; **{} seed(s) without valid loads**".format(len(pr) - len(ps))
    param_line += "."
    summary_lines.append(param_line)
    L.append(param_line)
    L.append("")
    L.append("Generated in {:.0f} s ({} wheelload-sim runs, {} at a time).".format(elapsed, len(jobs), args.jobs))
    L.append("<!-- END pitch-accuracy -->")

    with open(args.doc) as f:
        has_block = "<!-- BEGIN pitch-accuracy" in f.read()
    if not has_block:
        # First run: the block gets its own section at the end of the file.
        L = ["## The estimator with pitch (issue 14)", ""] + L
    replace_block(args.doc, "pitch-accuracy", L)
    print("\n".join(summary_lines))
    print("pitch-accuracy: wrote the block into {} ({:.0f} s)".format(args.doc, elapsed))


if __name__ == "__main__":
    main()
