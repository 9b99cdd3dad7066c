#!/usr/bin/python3
"""Rollover-warning benchmark (issue 17; a benchmark, not a timed test): runs the drives that lift
a wheel and the normal-driving set through wheelload-sim (the firmware in process, the truck
plant) and scores the warnings against the plant's truth. Writes the block `rollover-results` of
docs/rollover.md; prints the same tables.

Usage: scripts/rollover-bench.py [--build DIR] [--doc FILE] [--jobs N] [--normal-hours H]
                                 [--keep DIR] [--quick] [--baseline-margins M,M...] [--lift-roads N]

Lift set: steady-turn steering ramps to lift-off (payload 0.5 / 1.0 / 1.2 of the design, the
payload's CG at its design height and 0.4 m higher), J-turns, fishhooks and single and double
steering lane changes at rising speeds. A run counts in the lift figures when the plant lifts a
wheel (summary.json first_wheel_lift_s); the others are listed as "no lift". Each lift drive runs
on a class-A road (seed 1), and with --lift-roads N on N roads (seeds 1..N; the drives on road k > 1
named -road<k>): on a road, the first tyre off it is often the unloaded side's tyre of the
semitrailer's rear axle, lifted by the road's dynamic load before the roll alone would lift it,
and where that happens differs from road to road.
Normal set: the accuracy matrix's drives (classes A..D x 40..100 km/h, straight and double lane
change at 2 m/s^2), the same lane change by the steering wheel on classes A and B, long curves (steering ramps to a held angle whose true |LTR| stays below 0.6)
and roundabouts, until --normal-hours of driving: more hours are more rounds of these drives (each
at most 190 s, each round on its own road and noise seeds, named -r2, -r3, ...), not longer
ones; a run whose true |LTR| reaches 0.6 is not normal driving and is reported, not counted.

Per lift run: the lead time of the first warning (level >= 2: warning or imminent) before the
first true wheel lift, and that of the baseline (the lateral-acceleration trigger, scaled by the
estimated load and CG height, that the firmware runs beside the predictor). Per normal hour:
the warnings (level rises to >= 2) and advisories. The prediction error: the published LTR
prediction (LtrPredicted, 0.5 s ahead) against the plant's true vehicle LTR 0.5 s later, RMS
over every scored instant of every drive up to the first lift.

Equal false-alarm rate (--baseline-margins): every drive again for each margin, with the
firmware's baseline_margin set to it through the scenario's "rollover" object (the predictor does
not read it: its figures are checked to be the same run for run). The comparison is then made
against the most sensitive margin whose false alarms on the normal set are no more than the
predictor's.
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

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(HERE, "lib"))
from results_block import replace_block  # noqa: E402

PREDICTION_AHEAD_S = 0.5
WARNING = 2
NORMAL_LTR_LIMIT = 0.6
# The steering lane change of the normal set: km/h -> steering-wheel amplitude (rad) for a 2 m/s^2
# peak on the reference truck.
STEER_DLC_AMPLITUDE_RAD = {40: 1.997, 60: 1.098, 80: 0.737, 100: 0.555}
# The normal set's drives are at most this long (the default 2 h: 38 drives of 189 s).
NORMAL_DRIVE_MAX_S = 190.0


def firmware_default(field):
    """A RolloverConfig default as the firmware's header has it (the main runs set none)."""
    import re
    path = os.path.join(ROOT, "firmware", "app", "include", "wheelload", "app", "rollover_monitor.hpp")
    with open(path) as f:
        m = re.search(r"\bfloat\s+" + field + r"\s*=\s*([0-9.eE+-]+)f\s*;", f.read())
    if not m:
        raise SystemExit(f"rollover-bench: no default of {field} in {path}")
    return float(m.group(1))


DEFAULT_BASELINE_MARGIN = firmware_default("baseline_margin")


# The reference vehicle's design payload (vehicles/reference.json): 14 t, CG 2.443 m above the road.
DESIGN_PAYLOAD = {"mass_kg": 14000.0, "cg_height_m": 2.443, "roll_inertia_kgm2": 12367.0,
                  "pitch_inertia_kgm2": 202813.0}


def payload_with_cg_raise(fraction, raise_m):
    """The design payload scaled by `fraction` (mass and inertias), its CG raised by raise_m."""
    return {"mass_kg": DESIGN_PAYLOAD["mass_kg"] * fraction,
            "cg_height_m": DESIGN_PAYLOAD["cg_height_m"] + raise_m,
            "roll_inertia_kgm2": DESIGN_PAYLOAD["roll_inertia_kgm2"] * fraction,
            "pitch_inertia_kgm2": DESIGN_PAYLOAD["pitch_inertia_kgm2"] * fraction}


def scenario(name, duration_s, speed_kmh, manoeuvre, payload_fraction=1.0, cg_raise_m=0.0,
             road_class="B", seed=1, output_hz=200):
    """A scenario file's dict: the truck plant at the reference bus profile, sensor noise on."""
    plant = {"model": "truck", "payload_fraction": payload_fraction}
    if cg_raise_m:
        plant = {"model": "truck", "payload": payload_with_cg_raise(payload_fraction, cg_raise_m)}
    return {
        "name": name,
        "duration_s": duration_s,
        "plant": plant,
        "speed": {"kmh": speed_kmh},
        "manoeuvre": manoeuvre,
        "road": {"type": "iso8608", "class": road_class, "seed": seed},
        "seed": seed,
        "output": {"rate_hz": output_hz, "metrics_start_s": 1.0},
    }


# The steering-driven manoeuvres (docs/scenarios.md, "Steering-driven manoeuvres"), each at a
# fixed steering-wheel input, driven at rising speeds: the slower runs of a kind may lift no wheel
# (they are listed, not counted), the faster ones lift one, as in a track test series.
def steering_manoeuvre(kind):
    if kind == "steer_ramp":  # quasi-steady: 0.1 rad/s of steering wheel, on to 4 rad
        return {"type": "steer_ramp", "start_s": 2, "amplitude_rad": 4.0, "rate_radps": 0.1}, 45.0
    if kind == "j_turn":      # 3 rad/s (172 deg/s) to 1.8 rad, held
        return {"type": "j_turn", "start_s": 2, "amplitude_rad": 1.8, "rate_radps": 3.0}, 10.0
    if kind == "fishhook":    # NHTSA-like: 12 rad/s to 1.6 rad, 0.5 s, to 1.6 rad the other way
        return {"type": "fishhook", "start_s": 2, "amplitude_rad": 1.6, "rate_radps": 12.0, "hold_s": 0.5,
                "counter_amplitude_rad": 1.6}, 10.0
    if kind == "steer_lane_change":  # one 0.4 Hz sine of 1.0 rad
        return {"type": "steer_lane_change", "start_s": 2, "amplitude_rad": 1.0, "period_s": 2.5, "sines": 1}, 10.0
    if kind == "steer_double_lane_change":
        return {"type": "steer_lane_change", "start_s": 2, "amplitude_rad": 1.0, "period_s": 2.5, "gap_s": 1.5,
                "sines": 2}, 14.0
    raise ValueError(kind)


def steering_drive(kind, speed_kmh, payload_fraction, cg_raise_m, tag, road=1):
    m, duration_s = steering_manoeuvre(kind)
    name = f"{kind}-{speed_kmh}kmh-{tag}" + (f"-road{road}" if road != 1 else "")
    # On a test track's smooth road (ISO 8608 class A): on a rougher one a single tyre of a
    # tri-axle group hops off the road for an instant well below the rollover threshold.
    return name, scenario(name, duration_s, speed_kmh, m, payload_fraction, cg_raise_m, road_class="A", seed=road)


def roundabouts():
    """Roundabouts at urban speeds, left (right-hand traffic) with the entry and exit swerves:
    a steering-wheel sine to the right, the circle held to the left, a sine out."""
    out = []
    for v, amp in ((20, 4.0), (25, 3.0), (30, 2.2)):
        out.append((f"roundabout-{v}", v, {"type": "j_turn", "start_s": 3, "amplitude_rad": amp, "rate_radps": 1.0}, "B"))
    return out


def lift_drives(quick, roads=1):
    """(name, scenario dict) of every drive meant to reach a wheel lift, on roads 1..`roads`."""
    drives = []
    payloads = [1.0] if quick else [0.5, 1.0, 1.2]
    cg_raises = [0.0] if quick else [0.0, 0.4]
    for road in range(1, roads + 1):
        for pf in payloads:
            for dz in cg_raises:
                tag = f"p{pf:g}-cg+{dz:g}"
                for v in ([60] if quick else [50, 70]):
                    drives.append(steering_drive("steer_ramp", v, pf, dz, tag, road))
                for v in ([70] if quick else [50, 60, 70, 80, 90]):
                    drives.append(steering_drive("j_turn", v, pf, dz, tag, road))
                    drives.append(steering_drive("fishhook", v, pf, dz, tag, road))
                for v in ([100] if quick else [80, 90, 100, 110]):
                    drives.append(steering_drive("steer_lane_change", v, pf, dz, tag, road))
                    drives.append(steering_drive("steer_double_lane_change", v, pf, dz, tag, road))
    return drives


def normal_drives(hours, quick):
    """The normal-driving set: (name, scenario dict), about `hours` of driving in all."""
    cells = []
    for cls in ("A", "B", "C", "D"):
        for v in (40, 60, 80, 100):
            cells.append((f"straight-{cls}-{v}", v, {"type": "straight"}, cls))
            cells.append((f"dlc-{cls}-{v}", v, {"type": "double_lane_change", "start_s": 5, "period_s": 3,
                                                   "gap_s": 2, "peak_mps2": 2.0}, cls))
    # The same lane change by the steering wheel, through the yaw-plane model: there the steering
    # leads a_y as on a truck, where the a_y-driven one's kinematic steering leads nothing. The
    # steering-wheel amplitude per speed gives a 2.0 m/s^2 peak on the reference truck at its
    # design payload (wheelload-sim, class A: 1.458, 0.648, 0.365 and 0.233 rad gave 1.46, 1.18, 0.99
    # and 0.84 m/s^2; scaled to 2.0, the peaks were 2.00, 1.99, 2.00, 2.00 m/s^2).
    for cls in ("A", "B"):
        for v, amp in STEER_DLC_AMPLITUDE_RAD.items():
            cells.append((f"sdlc-{cls}-{v}", v, {"type": "steer_lane_change", "start_s": 5, "amplitude_rad": amp,
                                                   "period_s": 3, "gap_s": 2, "sines": 2}, cls))
    # Long curves: a motorway bend and a rural curve, held (a_y 1.0 and 1.5 m/s^2, either side).
    for v, ay in ((90, 1.0), (70, 1.5), (60, -1.5)):
        cells.append((f"curve-{v}-{ay:g}", v, {"type": "steady_turn", "start_s": 3, "ramp_s": 4, "peak_mps2": ay}, "B"))
    cells.extend(roundabouts())
    if quick:
        cells = cells[::8]
    # More hours are more rounds of the cells, each round on new roads and sensor noise (its own
    # seeds), not longer drives: a longer drive is one manoeuvre and a long straight, and on the
    # rougher roads a longer drive is likelier to reach a true |LTR| of 0.6 and drop out.
    rounds = max(1, math.ceil(hours * 3600.0 / (len(cells) * NORMAL_DRIVE_MAX_S) - 1e-9))
    each_s = max(20.0, hours * 3600.0 / (len(cells) * rounds))
    out = []
    for r in range(rounds):
        for i, (name, v, m, cls) in enumerate(cells):
            tag = name if r == 0 else f"{name}-r{r + 1}"
            out.append((tag, scenario(tag, each_s, v, m, road_class=cls, seed=r * 1000 + i + 1, output_hz=50)))
    return out
# ------------------------------------------------------------------ running and scoring
def run_sim(build, scenario, work):
    os.makedirs(work, exist_ok=True)
    path = os.path.join(work, "scenario-in.json")
    with open(path, "w") as f:
        json.dump(scenario, f, indent=1)
    out = os.path.join(work, "out")
    r = subprocess.run([os.path.join(build, "bin", "wheelload-sim"), "--scenario", path, "--out", out,
                        "--estimator", "ecu", "--quiet"], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{scenario['name']}: wheelload-sim exit {r.returncode}: {r.stderr.strip()}")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    rows = []
    with open(os.path.join(out, "timeseries.csv")) as f:
        for row in csv.DictReader(f):
            rows.append(row)
    return summary, rows


def num(x):
    if x is None or x == "":
        return math.nan
    return float(x)


def score_run(name, scen, summary, rows):
    """The figures of one run (pure function of the run's outputs)."""
    t = [num(r["t_s"]) for r in rows]
    # The firmware predicts the worst axle's LTR (signed): the truth to compare is the true
    # worst axle's, of the three lumped axles (tractor front, tractor rear, semitrailer).
    ltr_true = [max((num(r[f"true_ltr_axle{j}"]) for j in (1, 2, 3)), key=abs) for r in rows]
    pred = [num(r.get("pred_ltr")) for r in rows]
    # The manoeuvre's start: the earliest a predictor can react to it.
    onset = float(scen.get("manoeuvre", {}).get("start_s", 0.0))
    # The first wheel lift: the first instant a real axle's tyre is off the road (load 0) and
    # stays off for 50 ms (harness::kSustainedLift_s); an instant's hop over a road bump is not
    # the roll's lift (first_wheel_lift_s, the instantaneous one, is kept beside it). Both and
    # the warnings below are timed at the observer's step (1 ms), not at the rows' 20 ms.
    if "first_sustained_wheel_lift_s" not in summary or "rollover_events" not in summary:
        raise RuntimeError(f"{name}: summary.json has no first_sustained_wheel_lift_s / rollover_events "
                           "(a wheelload-sim older than the bench: rebuild)")
    if summary.get("rollover_events_dropped", 0):
        raise RuntimeError(f"{name}: summary.json dropped {summary['rollover_events_dropped']} rollover events")
    lift = summary["first_sustained_wheel_lift_s"]
    if lift is None and summary.get("rolled_over_at_s") is not None:
        lift = summary.get("first_wheel_lift_s")
    end = lift if lift is not None else (t[-1] if t else 0.0)
    # [t_s, level, baseline trigger] at each change as it reached the harness (-1: n/a).
    events = [(float(e[0]), int(e[1]), int(e[2])) for e in summary["rollover_events"]]

    def first(index, pred_fn):
        for e in events:
            if pred_fn(e[index]):
                return e[0]
        return None

    # Onsets: rises of the level to >= WARNING (a warning held for a whole curve is one).
    warnings = advisories = baseline_onsets = 0
    prev_level = prev_base = 0
    for _, level, base in events:
        level, base = max(level, 0), max(base, 0)
        if level >= WARNING > prev_level:
            warnings += 1
        if level >= 1 > prev_level:
            advisories += 1
        if base and not prev_base:
            baseline_onsets += 1
        prev_level, prev_base = level, base
    # Prediction error: rows are at a fixed output rate; the truth PREDICTION_AHEAD_S later.
    dt = (t[1] - t[0]) if len(t) > 1 else 0.005
    k = int(round(PREDICTION_AHEAD_S / dt))
    errs = []
    for i in range(len(t) - k):
        if t[i + k] > end or math.isnan(pred[i]) or math.isnan(ltr_true[i + k]):
            continue
        errs.append(pred[i] - ltr_true[i + k])
    # The true worst lumped axle's |LTR| at the first lift: a real axle of a group lifts before its
    # lumped axle's LTR reaches 1 (what the monitor's lift_ltr stands for).
    ltr_at_lift = None
    if lift is not None:
        for ti, x in zip(t, ltr_true):
            if ti >= lift - 1e-9 and not math.isnan(x):
                ltr_at_lift = abs(x)
                break
    return {
        "name": name,
        "first_lift_s": lift,
        "true_ltr_at_lift": ltr_at_lift,
        "first_hop_s": summary.get("first_wheel_lift_s"),
        "onset_s": onset,
        "rolled_over_at_s": summary.get("rolled_over_at_s"),
        "max_true_abs_ltr": max((abs(x) for x in ltr_true if not math.isnan(x)), default=math.nan),
        "first_warning_s": first(1, lambda v: v >= WARNING),
        "first_imminent_s": first(1, lambda v: v >= 3),
        "first_baseline_s": first(2, lambda v: v >= 1),
        "warnings": warnings,
        "advisories": advisories,
        "baseline_onsets": baseline_onsets,
        "duration_s": t[-1] - t[0] if t else 0.0,
        "sq_err": sum(e * e for e in errs),
        "n_err": len(errs),
    }


def run_one(build, workroot, name, scen):
    summary, rows = run_sim(build, scen, os.path.join(workroot, name))
    return score_run(name, scen, summary, rows)


def fmt_s(x):
    return "—" if x is None else f"{x:.2f}"


def median(xs):
    xs = sorted(xs)
    if not xs:
        return None
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


# The lead the issue asks for, and the runs where a monitor reacting to the driver can have it.
TARGET_LEAD_S = 1.0


def warned_in_time(r):
    """The run's first warning came at least TARGET_LEAD_S before its lift (summarise sets lead_s)."""
    return r.get("lead_s") is not None and r["lead_s"] >= TARGET_LEAD_S


def feasible_run(r):
    """A lifting run whose wheel lifts at least TARGET_LEAD_S after the manoeuvre starts."""
    return r["first_lift_s"] - r["onset_s"] >= TARGET_LEAD_S


def summarise(lift, normal):
    lifted = [r for r in lift if r["first_lift_s"] is not None]
    no_lift = [r for r in lift if r["first_lift_s"] is None]
    leads, base_leads, gains = [], [], []
    ok = 0
    # Runs whose wheel lifts less than 1 s after the manoeuvre starts cannot be warned 1 s ahead
    # by anything that reacts to the driver's input: counted apart as well.
    feasible = [r for r in lifted if feasible_run(r)]
    ok_feasible = 0
    for r in lifted:
        lead = None if r["first_warning_s"] is None or r["first_warning_s"] > r["first_lift_s"] else \
            r["first_lift_s"] - r["first_warning_s"]
        blead = None if r["first_baseline_s"] is None or r["first_baseline_s"] > r["first_lift_s"] else \
            r["first_lift_s"] - r["first_baseline_s"]
        r["lead_s"], r["baseline_lead_s"] = lead, blead
        if lead is not None:
            leads.append(lead)
            ok += warned_in_time(r)
            ok_feasible += warned_in_time(r) and r in feasible
        if blead is not None:
            base_leads.append(blead)
        gains.append((lead or 0.0) - (blead or 0.0))
    normal_ok = [r for r in normal if r["max_true_abs_ltr"] < NORMAL_LTR_LIMIT]
    normal_h = sum(r["duration_s"] for r in normal_ok) / 3600.0
    sq = sum(r["sq_err"] for r in lift + normal)
    n = sum(r["n_err"] for r in lift + normal)
    return {
        "lift_runs": len(lift), "lifted": len(lifted), "no_lift": [r["name"] for r in no_lift],
        "warned_1s_before": ok, "warned_1s_share": ok / len(lifted) if lifted else None,
        "feasible": len(feasible), "warned_1s_feasible": ok_feasible,
        "warned_1s_feasible_share": ok_feasible / len(feasible) if feasible else None,
        "missed": [r["name"] for r in lifted if r["lead_s"] is None],
        "lead_median_s": median(leads), "lead_min_s": min(leads) if leads else None,
        "baseline_lead_median_s": median(base_leads), "baseline_missed": sum(r["baseline_lead_s"] is None for r in lifted),
        "gain_median_s": median(gains), "gain_min_s": min(gains) if gains else None,
        "gain_0p5_share": sum(g >= 0.5 for g in gains) / len(gains) if gains else None,
        "normal_hours": normal_h, "normal_excluded": [r["name"] for r in normal if r not in normal_ok],
        "normal_warnings": sum(r["warnings"] for r in normal_ok),
        "normal_advisories": sum(r["advisories"] for r in normal_ok),
        "normal_baseline_onsets": sum(r["baseline_onsets"] for r in normal_ok),
        "normal_max_true_abs_ltr": max((r["max_true_abs_ltr"] for r in normal_ok), default=None),
        "excluded_hours": sum(r["duration_s"] for r in normal if r not in normal_ok) / 3600.0,
        "excluded_warnings": sum(r["warnings"] for r in normal if r not in normal_ok),
        "excluded_baseline_onsets": sum(r["baseline_onsets"] for r in normal if r not in normal_ok),
        # Of those, the drives where a tyre really left the road (the lift rule: 50 ms off): a
        # warning there is not a false alarm of a lift, though the road made it, not a roll.
        "excluded_lifting": [r["name"] for r in normal if r not in normal_ok and r["first_lift_s"] is not None],
        "excluded_warnings_no_lift": sum(r["warnings"] for r in normal if r not in normal_ok and r["first_lift_s"] is None),
        "excluded_hours_no_lift": sum(r["duration_s"] for r in normal
                                      if r not in normal_ok and r["first_lift_s"] is None) / 3600.0,
        "prediction_rms": math.sqrt(sq / n) if n else None, "prediction_samples": n,
        "ltr_at_lift_median": median([r["true_ltr_at_lift"] for r in lifted if r.get("true_ltr_at_lift") is not None]),
        "ltr_at_lift_min": min((r["true_ltr_at_lift"] for r in lifted if r.get("true_ltr_at_lift") is not None), default=None),
        "by_kind": by_kind(lifted),
        "by_road": by_road(lifted),
        "feasible_missed_by_time": feasible_missed_by_time(feasible),
    }


# The buckets of feasible_missed_by_time: seconds from the manoeuvre's start to the lift.
MISSED_TIME_BUCKETS = ((1.0, 1.25), (1.25, 2.0), (2.0, math.inf))


def feasible_missed_by_time(feasible):
    """The feasible runs not warned >= 1.0 s ahead, counted by how long after the manoeuvre's
    start they lift: a run that lifts 1.1 s after it needs a warning 0.1 s after the wheel moves."""
    out = []
    for lo, hi in MISSED_TIME_BUCKETS:
        n = sum(1 for r in feasible if lo <= r["first_lift_s"] - r["onset_s"] < hi
                and not warned_in_time(r))
        out.append({"from_s": lo, "to_s": None if math.isinf(hi) else hi, "runs": n})
    return out


def road_of(name):
    """The road (seed) a lift drive ran on: 1 unless its name ends in -road<k>."""
    tail = name.rsplit("-", 1)[-1]
    return int(tail[4:]) if tail.startswith("road") and tail[4:].isdigit() else 1


def by_road(lifted):
    """Per road: lifting runs, those warned >= 1.0 s ahead, and the same among the feasible ones."""
    out = {}
    for r in lifted:
        d = out.setdefault(str(road_of(r["name"])), {"runs": 0, "ok": 0, "feasible": 0, "ok_feasible": 0})
        ok, feasible = warned_in_time(r), feasible_run(r)
        d["runs"] += 1
        d["ok"] += ok
        d["feasible"] += feasible
        d["ok_feasible"] += ok and feasible
    return dict(sorted(out.items(), key=lambda kv: int(kv[0])))


def by_kind(lifted):
    """Per manoeuvre kind: runs, runs warned >= 1.0 s ahead, median lead and median gain."""
    out = {}
    for r in lifted:
        kind = r["name"].split("-")[0]
        d = out.setdefault(kind, {"runs": 0, "ok": 0, "leads": [], "gains": []})
        d["runs"] += 1
        d["ok"] += warned_in_time(r)
        d["leads"].append(r.get("lead_s") or 0.0)
        d["gains"].append((r.get("lead_s") or 0.0) - (r.get("baseline_lead_s") or 0.0))
    return {k: {"runs": d["runs"], "ok": d["ok"], "lead_median_s": median(d["leads"]),
                "gain_median_s": median(d["gains"])} for k, d in out.items()}


def tables(lift, agg):
    lines = ["| drive | manoeuvre start (s) | first lift (s) | warning (s) | lead (s) | baseline (s) | baseline lead (s) |",
             "|---|---|---|---|---|---|---|"]
    for r in lift:
        if r["first_lift_s"] is None:
            continue
        lines.append(f"| {r['name']} | {fmt_s(r['onset_s'])} | {fmt_s(r['first_lift_s'])} | {fmt_s(r['first_warning_s'])} | "
                     f"{fmt_s(r.get('lead_s'))} | {fmt_s(r['first_baseline_s'])} | {fmt_s(r.get('baseline_lead_s'))} |")
    share = agg["warned_1s_share"]
    # The gain target is at an equal false-alarm rate: with a sweep, against the margin chosen.
    g = agg
    g_where = f"at the default margin {DEFAULT_BASELINE_MARGIN:.2f}"
    sweep = sweep_table(agg, agg["baseline_sweep"]) if agg.get("baseline_sweep") else None
    if sweep is not None:
        chosen = sweep[2]
        if chosen is not None:
            g = chosen
            g_where = (f"at the equal false-alarm margin "
                       f"{chosen['margin'] if chosen['margin'] is not None else DEFAULT_BASELINE_MARGIN:.2f}")
    per10h = agg["normal_warnings"] / agg["normal_hours"] * 10.0 if agg["normal_hours"] else None
    b10h = agg["normal_baseline_onsets"] / agg["normal_hours"] * 10.0 if agg["normal_hours"] else None
    head = [
        "| target | result | figure |",
        "|---|---|---|",
        f"| warning >= 1.0 s before the first lift in >= 95 % of lifting runs | "
        f"{'met' if share is not None and share >= 0.95 else 'missed'} | "
        f"{agg['warned_1s_before']} of {agg['lifted']} runs ({100 * (share or 0):.0f} %); lead median "
        f"{fmt_s(agg['lead_median_s'])} s, least {fmt_s(agg['lead_min_s'])} s |",
        f"| the same, among the runs that lift >= 1.0 s after the manoeuvre starts | "
        f"{'met' if (agg['warned_1s_feasible_share'] or 0) >= 0.95 else 'missed'} | {agg['warned_1s_feasible']} of "
        f"{agg['feasible']} runs ({100 * (agg['warned_1s_feasible_share'] or 0):.0f} %) |",
        f"| >= 0.5 s earlier than the lateral-acceleration baseline at an equal false-alarm rate | "
        f"{'met' if (g['gain_0p5_share'] or 0) >= 0.95 else 'missed'} | {g_where}: median gain {fmt_s(g['gain_median_s'])} s, "
        f"least {fmt_s(g['gain_min_s'])} s, >= 0.5 s in {100 * (g['gain_0p5_share'] or 0):.0f} % of runs; "
        f"baseline lead median {fmt_s(g['baseline_lead_median_s'])} s, it missed {g['baseline_missed']} |",
        f"| at most one warning per 10 h of normal driving | "
        f"{'met' if per10h is not None and per10h <= 1.0 else 'missed'} | {agg['normal_warnings']} warnings in "
        f"{agg['normal_hours']:.2f} h ({fmt_s(per10h)} per 10 h; advisories {agg['normal_advisories']}; baseline "
        f"{agg['normal_baseline_onsets']} = {fmt_s(b10h)} per 10 h); true |LTR| at most "
        f"{fmt_s(agg['normal_max_true_abs_ltr'])} |",
        f"| prediction error, LTR 0.5 s ahead | reported | RMS {agg['prediction_rms']:.4f} over "
        f"{agg['prediction_samples']} instants |" if agg["prediction_rms"] is not None else
        "| prediction error, LTR 0.5 s ahead | — | no prediction published |",
    ]
    extra = []
    if sweep is not None:
        lines_s, note, _ = sweep
        extra += ["Equal false-alarm rate: the baseline at each margin (every drive run again with it):", ""] + lines_s + [""] + \
            [" ".join(note), ""]
    if agg.get("by_kind"):
        extra.append("| manoeuvre | lifting runs | warned >= 1.0 s ahead | median lead (s) | median gain over the baseline (s) |")
        extra.append("|---|---|---|---|---|")
        for k, d in agg["by_kind"].items():
            extra.append(f"| {k} | {d['runs']} | {d['ok']} | {fmt_s(d['lead_median_s'])} | {fmt_s(d['gain_median_s'])} |")
        extra.append("")
    if len(agg.get("by_road") or {}) > 1:
        extra.append("| road (class A, seed) | lifting runs | warned >= 1.0 s ahead | feasible | of them warned >= 1.0 s ahead |")
        extra.append("|---|---|---|---|---|")
        for k, d in agg["by_road"].items():
            extra.append(f"| {k} | {d['runs']} | {d['ok']} | {d['feasible']} | {d['ok_feasible']} |")
        extra.append("")
    if agg.get("feasible_missed_by_time"):
        parts = [f"{b['runs']} lift {b['from_s']:g}-{b['to_s']:g} s after it" if b["to_s"] is not None
                 else f"{b['runs']} more than {b['from_s']:g} s after it" for b in agg["feasible_missed_by_time"]]
        total = sum(b["runs"] for b in agg["feasible_missed_by_time"])
        extra.append(f"Of the {total} feasible runs not warned 1.0 s ahead, counted from the manoeuvre's start: "
                     f"{', '.join(parts)}.")
    if agg.get("ltr_at_lift_median") is not None:
        extra.append(f"The true worst lumped axle's |LTR| at the first lift: median {agg['ltr_at_lift_median']:.2f}, "
                     f"least {agg['ltr_at_lift_min']:.2f} (a real axle's tyre, lifted by its dynamic load on the road, leaves the road "
                     f"before its lumped axle's LTR reaches 1).")
    if agg["no_lift"]:
        extra.append(f"Drives of the lift set that lifted no wheel (not counted): {', '.join(agg['no_lift'])}.")
    if agg["missed"]:
        extra.append(f"Lifting drives without a warning before the lift: {', '.join(agg['missed'])}.")
    if agg["normal_excluded"]:
        extra.append(f"Drives of the normal set whose true |LTR| reached {NORMAL_LTR_LIMIT} (not counted above; on "
                     f"the rougher roads the road alone moves a lumped axle's LTR that far): "
                     f"{', '.join(agg['normal_excluded'])}; on them, {agg['excluded_hours']:.2f} h, the predictor "
                     f"warned {agg['excluded_warnings']} times and the baseline {agg['excluded_baseline_onsets']}.")
        if "excluded_lifting" in agg:
            extra.append(f"Of these, a tyre left the road (50 ms or more) on {', '.join(agg['excluded_lifting']) or 'none'}; "
                         f"on the others ({agg['excluded_hours_no_lift']:.2f} h, no wheel off the road) the predictor "
                         f"warned {agg['excluded_warnings_no_lift']} times.")
    return head, lines, extra


def run_drives(build, work, drives, jobs, tag=""):
    """Runs (set, name, scenario) drives, `jobs` at once; returns {(set, name): figures}."""
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as ex:
        futs = {ex.submit(run_one, build, os.path.join(work, tag) if tag else work, name, scen): (set_, name)
                for set_, name, scen in drives}
        for f in concurrent.futures.as_completed(futs):
            set_, name = futs[f]
            results[(set_, name)] = f.result()
            print(f"  {tag + ' ' if tag else ''}{set_:6} {name}: lift {fmt_s(results[(set_, name)]['first_lift_s'])} "
                  f"warning {fmt_s(results[(set_, name)]['first_warning_s'])} "
                  f"baseline {fmt_s(results[(set_, name)]['first_baseline_s'])}", file=sys.stderr)
    return results


def with_baseline_margin(scen, margin):
    out = json.loads(json.dumps(scen))
    out.setdefault("rollover", {})["baseline_margin"] = margin
    return out


def sweep_entry(margin, lift_r, normal_r, base_lift, base_normal):
    """One margin's figures: the baseline's from its own runs, the predictor's from the main runs
    (which must be the same: the margin is the baseline's alone)."""
    by_name = {r["name"]: r for r in base_lift + base_normal}
    differ = [r["name"] for r in lift_r + normal_r
              if (r["first_warning_s"], r["warnings"]) != (by_name[r["name"]]["first_warning_s"], by_name[r["name"]]["warnings"])]
    return baseline_row(margin, summarise([dict(r) for r in lift_r], [dict(r) for r in normal_r]), differ)


# What a row of the equal-false-alarm table takes from a summary (summarise()).
BASELINE_ROW_KEYS = ("normal_hours", "normal_baseline_onsets", "excluded_baseline_onsets", "excluded_hours",
                     "baseline_lead_median_s", "baseline_missed", "gain_median_s", "gain_0p5_share", "gain_min_s")


def baseline_row(margin, agg, differ):
    """One margin's row (None: the default margin, the main runs)."""
    return dict({k: agg[k] for k in BASELINE_ROW_KEYS}, margin=margin, predictor_differs=differ)


def sweep_table(agg, sweep):
    """The equal-false-alarm comparison: the default margin's row from the main runs, then each
    margin swept; the margin the comparison is made at is the most sensitive one whose normal-set
    false alarms per 10 h are no more than the predictor's."""
    rows = [baseline_row(None, agg, [])] + [dict(e) for e in sweep]  # copies: per10h is the table's
    pred10h = agg["normal_warnings"] / agg["normal_hours"] * 10.0 if agg["normal_hours"] else math.inf
    for r in rows:
        r["per10h"] = r["normal_baseline_onsets"] / r["normal_hours"] * 10.0 if r["normal_hours"] else math.inf
    equal = [r for r in rows if r["per10h"] <= pred10h]
    chosen = min(equal, key=lambda r: r["margin"] if r["margin"] is not None else DEFAULT_BASELINE_MARGIN) if equal else None
    lines = ["| baseline margin | its alarms on the normal set | per 10 h | on the excluded drives | baseline lead median (s) | "
             "baseline missed | predictor's median gain (s) | gain >= 0.5 s |",
             "|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: -(r["margin"] if r["margin"] is not None else DEFAULT_BASELINE_MARGIN)):
        m = r["margin"] if r["margin"] is not None else DEFAULT_BASELINE_MARGIN
        mark = " (default)" if r["margin"] is None else ""
        mark += " **equal false-alarm rate**" if r is chosen else ""
        lines.append(f"| {m:.2f}{mark} | {r['normal_baseline_onsets']} in {r['normal_hours']:.2f} h | {fmt_s(r['per10h'])} | "
                     f"{r['excluded_baseline_onsets']} in {r['excluded_hours']:.2f} h | {fmt_s(r['baseline_lead_median_s'])} | "
                     f"{r['baseline_missed']} | {fmt_s(r['gain_median_s'])} | {100 * (r['gain_0p5_share'] or 0):.0f} % |")
    differ = sorted({n for r in rows for n in r["predictor_differs"]})
    note = [f"The predictor's alarms on the same normal set: {agg['normal_warnings']} in {agg['normal_hours']:.2f} h "
            f"({fmt_s(pred10h)} per 10 h). The comparison margin is the lowest whose normal-set alarm rate is no higher."]
    if chosen is not None:
        m = chosen["margin"] if chosen["margin"] is not None else DEFAULT_BASELINE_MARGIN
        note.append(f"At it ({m:.2f}): median gain {fmt_s(chosen['gain_median_s'])} s, >= 0.5 s in "
                    f"{100 * (chosen['gain_0p5_share'] or 0):.0f} % of the lifting runs, least {fmt_s(chosen['gain_min_s'])} s.")
    if differ:
        note.append(f"**The predictor's figures differed between margins** (it must not read the baseline's): {', '.join(differ)}.")
    return lines, note, chosen


def render(lift, normal, sweep):
    """The summary and the doc block of a run (or of a --json file's runs)."""
    agg = summarise(lift, normal)
    if sweep:
        agg["baseline_sweep"] = sweep
    head, per_run, extra = tables(lift, agg)
    text = (["<!-- BEGIN rollover-results (generated by scripts/rollover-bench.py; do not edit) -->", ""] + head +
            [""] + extra + ([""] if extra else []) + per_run + ["", "<!-- END rollover-results -->"])
    return agg, text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "rollover.md"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--normal-hours", type=float, default=2.0)
    ap.add_argument("--keep", help="keep every run's outputs in this folder")
    ap.add_argument("--quick", action="store_true", help="a few drives only (a smoke run; the doc is not written)")
    ap.add_argument("--json", help="also write every run's figures here")
    ap.add_argument("--only", help="run only the drives whose name matches this regular expression (the doc is not written)")
    ap.add_argument("--from-json", help="render the tables (and the doc) from a --json file of an earlier run")
    ap.add_argument("--baseline-margins", help="equal false-alarm sweep: comma-separated baseline margins, each run over "
                    "every drive again (docs/rollover.md, \"Equal false-alarm rate\")")
    ap.add_argument("--lift-roads", type=int, default=1,
                    help="run each lift drive on this many class-A roads (seeds 1..N; default 1)")
    a = ap.parse_args()
    if a.from_json:
        with open(a.from_json) as f:
            d = json.load(f)
        _, text = render(d["lift"], d["normal"], d.get("baseline_sweep") or [])
        print("\n".join(text))
        replace_block(a.doc, "rollover-results", text)
        return
    if a.normal_hours <= 0 or a.jobs < 1:
        ap.error("--normal-hours must be > 0 and --jobs >= 1")
    if not 1 <= a.lift_roads <= 20:
        ap.error(f"--lift-roads: {a.lift_roads} is not in 1..20")
    margins = []
    if a.baseline_margins:
        try:
            margins = [float(x) for x in a.baseline_margins.split(",")]
        except ValueError:
            ap.error(f"--baseline-margins: {a.baseline_margins!r} is not a comma-separated list of numbers")
        if any(not (0.0 < m <= 2.0) for m in margins):
            ap.error("--baseline-margins: each margin must be in (0, 2] (the firmware's baseline_margin range)")
    work = a.keep or tempfile.mkdtemp(prefix="rollover-bench-")
    lift = lift_drives(a.quick, a.lift_roads)
    normal = normal_drives(a.normal_hours, a.quick)
    if a.only:
        import re
        lift = [d for d in lift if re.search(a.only, d[0])]
        normal = [d for d in normal if re.search(a.only, d[0])]
    drives = [(set_, name, scen) for set_, ds in (("lift", lift), ("normal", normal)) for name, scen in ds]
    results = run_drives(a.build, work, drives, a.jobs)
    lift_r = [results[("lift", n)] for n, _ in lift]
    normal_r = [results[("normal", n)] for n, _ in normal]
    sweep = []
    for m in margins:
        tag = f"margin-{m:g}"
        res = run_drives(a.build, work, [(set_, name, with_baseline_margin(scen, m)) for set_, name, scen in drives],
                         a.jobs, tag)
        sweep.append(sweep_entry(m, [res[("lift", n)] for n, _ in lift], [res[("normal", n)] for n, _ in normal],
                                 lift_r, normal_r))
    agg, text = render(lift_r, normal_r, sweep)
    print("\n".join(text))
    if a.json:
        with open(a.json, "w") as f:
            summary = {k: v for k, v in agg.items() if k != "baseline_sweep"}  # the sweep has its own key
            json.dump({"summary": summary, "lift": lift_r, "normal": normal_r, "baseline_sweep": sweep}, f, indent=1)
    if not a.quick and not a.only:
        replace_block(a.doc, "rollover-results", text)


if __name__ == "__main__":
    main()
