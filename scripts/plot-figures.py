#!/usr/bin/python3
"""Draws the seed's figures from a wheelload-sim run (by default the `default` scenario).

Usage: scripts/plot-figures.py DIR [--into OUTDIR] [--window T0 T1] [--force-window T0 T1]

Reads DIR/timeseries.csv (columns: docs/outputs.md) and writes into OUTDIR (default DIR):
  fig4_road.png                  road profile under the front wheels, left and right (seed Figure 4)
  fig5_deflections.png           estimated vs measured suspension deflections and roll angle, and
                                 estimated vs true rates (seed Figure 5)
  fig6_wheel_displacements.png   estimated vs true wheel vertical displacements (seed Figure 6)
  fig7_forces.png                estimated vs true vertical tyre forces, with the direct eq. 5 (Figure 7)
  ltr.png                        LTR during the lane changes, vehicle and per axle
Empty cells (the estimator flagged its estimate, e.g. before the road under every axle is known)
are drawn as gaps. Figures 5 and 6 show the window (default: 8 to 10 s, the first lane change) where
the 12 Hz wheel motion can be seen, Figure 7 7 to 12 s (the first lane change and its load transfer);
Figure 4 and the LTR show the whole run.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

WHEELS = ["front left", "front right", "rear left", "rear right", "semitrailer left", "semitrailer right"]
C_TRUE, C_EST, C_MEAS, C_DIRECT = "black", "tab:red", "tab:blue", "0.6"


def read(path):
    with open(path, newline="") as f:
        rows = csv.reader(f)
        header = next(rows)
        cols = {h: [] for h in header}
        for row in rows:
            for h, v in zip(header, row):
                cols[h].append(float(v) if v != "" else math.nan)
    return cols


def window(cols, t0, t1):
    idx = [i for i, t in enumerate(cols["t_s"]) if t0 <= t <= t1]
    return {k: [v[i] for i in idx] for k, v in cols.items()}


def finish(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("plot-figures: wrote", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", help="a wheelload-sim output folder")
    ap.add_argument("--into", help="where the PNG files go (default: DIR)")
    ap.add_argument("--window", nargs=2, type=float, default=[8.0, 10.0], metavar=("T0", "T1"),
                    help="time window of Figures 5 and 6 (s)")
    ap.add_argument("--force-window", nargs=2, type=float, default=[7.0, 12.0], metavar=("T0", "T1"),
                    help="time window of Figure 7 (s)")
    args = ap.parse_args()
    src = os.path.join(args.dir, "timeseries.csv")
    if not os.path.exists(src):
        sys.exit("plot-figures: {} not found (run wheelload-sim --out {} first)".format(src, args.dir))
    out = args.into or args.dir
    os.makedirs(out, exist_ok=True)
    d = read(src)
    label = ""
    try:
        s = json.load(open(os.path.join(args.dir, "summary.json")))
        label = "scenario '{}', plant {}, estimator {}".format(s["scenario"], s["plant"], s["estimator"])
    except (OSError, ValueError, KeyError):
        pass
    t = d["t_s"]
    w = window(d, *args.window)
    tw = w["t_s"]
    wlabel = "{:g} to {:g} s".format(*args.window)

    # Figure 4: road inputs.
    fig, ax = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    ax[0].plot(t, [1e3 * v for v in d["road1_m"]], lw=0.8, label="left track (wheel 1)")
    ax[0].plot(t, [1e3 * v for v in d["road2_m"]], lw=0.8, label="right track (wheel 2)")
    ax[0].set_ylabel("road elevation (mm)")
    ax[0].legend(loc="upper right")
    ax[0].set_title("Road profile under the front axle" + (" - " + label if label else ""), fontsize=10)
    ax[1].plot(t, [1e3 * (a - b) for a, b in zip(d["road1_m"], d["road2_m"])], lw=0.8, color="tab:green")
    ax[1].set_ylabel("left - right (mm)")
    ax[1].set_xlabel("time (s)")
    for a in ax:
        a.grid(alpha=0.3)
    finish(fig, os.path.join(out, "fig4_road.png"))

    # Figure 5: deflections, roll angle and their rates.
    coords = [("q1", "m", "front left deflection", 1e3, "mm"), ("q3", "m", "rear left deflection", 1e3, "mm"),
              ("q5", "m", "semitrailer left deflection", 1e3, "mm"), ("theta", "rad", "roll angle", 1e3, "mrad")]
    fig, ax = plt.subplots(len(coords), 2, figsize=(12, 10), sharex=True)
    for r, (name, unit, title, k, ku) in enumerate(coords):
        pos = "{}_{}".format(name, unit)
        rate = "{}d_{}".format(name, "mps" if unit == "m" else "radps")
        a = ax[r][0]
        a.plot(tw, [k * v for v in w["meas_" + pos]], color=C_MEAS, lw=0.6, alpha=0.7, label="measured")
        a.plot(tw, [k * v for v in w["est_" + pos]], color=C_EST, lw=1.0, label="estimated")
        a.plot(tw, [k * v for v in w["true_" + pos]], color=C_TRUE, lw=0.8, ls="--", label="true")
        a.set_ylabel("{} ({})".format(title, ku), fontsize=8)
        a = ax[r][1]
        a.plot(tw, [k * v for v in w["est_" + rate]], color=C_EST, lw=1.0, label="estimated")
        a.plot(tw, [k * v for v in w["true_" + rate]], color=C_TRUE, lw=0.8, ls="--", label="true")
        a.set_ylabel("its rate ({}/s)".format(ku), fontsize=8)
    ax[0][0].legend(loc="upper right", fontsize=8)
    ax[0][1].legend(loc="upper right", fontsize=8)
    ax[0][0].set_title("Positions: measured, estimated, true ({})".format(wlabel), fontsize=10)
    ax[0][1].set_title("Rates: estimated, true ({})".format(wlabel), fontsize=10)
    for a in ax.flat:
        a.grid(alpha=0.3)
    ax[-1][0].set_xlabel("time (s)")
    ax[-1][1].set_xlabel("time (s)")
    finish(fig, os.path.join(out, "fig5_deflections.png"))

    # Figure 6: wheel vertical displacements.
    fig, ax = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
    for i in range(6):
        a = ax[i // 2][i % 2]
        a.plot(tw, [1e3 * v for v in w["true_wheel{}_disp_m".format(i + 1)]], color=C_TRUE, lw=0.8, ls="--", label="true")
        a.plot(tw, [1e3 * v for v in w["est_wheel{}_disp_m".format(i + 1)]], color=C_EST, lw=1.0, label="estimated")
        a.set_title("wheel {} ({})".format(i + 1, WHEELS[i]), fontsize=9)
        a.set_ylabel("vertical displacement (mm)", fontsize=8)
        a.grid(alpha=0.3)
    ax[0][0].legend(loc="upper right", fontsize=8)
    for a in ax[-1]:
        a.set_xlabel("time (s)")
    fig.suptitle("Wheel vertical displacements, estimated vs true ({})".format(wlabel), fontsize=10)
    finish(fig, os.path.join(out, "fig6_wheel_displacements.png"))

    # Figure 7: vertical tyre forces.
    fw = window(d, *args.force_window)
    ft = fw["t_s"]
    fig, ax = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
    for i in range(6):
        a = ax[i // 2][i % 2]
        a.plot(ft, [1e-3 * v for v in fw["direct_load{}_N".format(i + 1)]], color=C_DIRECT, lw=0.6,
               label="direct eq. 5 on raw q")
        a.plot(ft, [1e-3 * v for v in fw["est_load{}_N".format(i + 1)]], color=C_EST, lw=0.9, label="estimated")
        a.plot(ft, [1e-3 * v for v in fw["true_load{}_N".format(i + 1)]], color=C_TRUE, lw=0.7, ls="--", label="true")
        a.set_title("wheel {} ({})".format(i + 1, WHEELS[i]), fontsize=9)
        a.set_ylabel("vertical force (kN)", fontsize=8)
        a.grid(alpha=0.3)
    ax[0][0].legend(loc="upper right", fontsize=7)
    for a in ax[-1]:
        a.set_xlabel("time (s)")
    fig.suptitle("Vertical tyre forces, estimated vs true ({:g} to {:g} s){}".format(
        args.force_window[0], args.force_window[1], " - " + label if label else ""), fontsize=10)
    finish(fig, os.path.join(out, "fig7_forces.png"))

    # LTR during the lane changes: the vehicle's and each axle's.
    fig, ax = plt.subplots(5, 1, figsize=(10, 11), sharex=True, gridspec_kw={"height_ratios": [1, 2, 1.5, 1.5, 1.5]})
    ax[0].plot(t, d["lateral_accel_mps2"], color="tab:purple", lw=0.9)
    ax[0].set_ylabel("a_y (m/s^2)", fontsize=8)
    ax[0].set_title("Load Transfer Ratio" + (" - " + label if label else ""), fontsize=10)
    series = [("true_ltr", "est_ltr", "vehicle LTR")] + [
        ("true_ltr_axle{}".format(j + 1), "est_ltr_axle{}".format(j + 1), name + " LTR")
        for j, name in enumerate(["front axle", "rear axle", "semitrailer axle"])]
    for a, (true_col, est_col, name) in zip(ax[1:], series):
        a.plot(t, d[true_col], color=C_TRUE, lw=0.7, label="true")
        a.plot(t, d[est_col], color=C_EST, lw=0.7, alpha=0.8, label="estimated")
        a.set_ylabel(name, fontsize=8)
        a.set_ylim(-1.05, 1.05)
    ax[1].legend(loc="upper right", fontsize=8)
    ax[-1].set_xlabel("time (s)")
    for a in ax:
        a.grid(alpha=0.3)
    finish(fig, os.path.join(out, "ltr.png"))

if __name__ == "__main__":
    main()
