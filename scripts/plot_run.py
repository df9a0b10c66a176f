#!/usr/bin/env python3
"""Plots of a `threedro run` against ground truth, as PNG files (matplotlib, headless Agg).

  plot_run.py --gt SEQDIR/applanix/radar_poses.csv --run OUTDIR --sequence NAME [--out DIR]

Writes into --out (default OUTDIR/plots):
  trajectory.png  top view (east/north) and elevation vs distance, every odometry variant vs GT
  velocity.png    radar-frame body velocity per axis vs GT over time (velocities/<seq>.csv)
  segments.png    KITTI translation error vs segment length (100..800 m, every 4th frame)
The error numbers of record come from `threedro evaluate` / report.md; the segment plot
recomputes them here only to draw them.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

VARIANTS = [("odometry_se2", "DRO"), ("odometry_no_vz", "3DRO No v_z"), ("odometry", "3DRO")]


def c_enu_sensor(yaw, pitch, roll):
    # Boreas convention: C = Rx(roll) Ry(pitch) Rz(yaw) with the elementary matrices of facts.md.
    cy, sy, cp, sp, cr, sr = (np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch),
                              np.cos(roll), np.sin(roll))
    rx = np.array([[1, 0, 0], [0, cr, sr], [0, -sr, cr]])
    ry = np.array([[cp, 0, -sp], [0, 1, 0], [sp, 0, cp]])
    rz = np.array([[cy, sy, 0], [-sy, cy, 0], [0, 0, 1]])
    return rx @ ry @ rz


def read_gt(path):
    d = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    t = d[:, 0].astype(np.int64)
    if t[0] > 10**17:  # nanoseconds in some older files
        t = t // 1000
    poses, v_body = [], []
    for row in d:
        c = c_enu_sensor(row[9], row[8], row[7])
        T = np.eye(4)
        T[:3, :3] = c
        T[:3, 3] = row[1:4]
        poses.append(T)
        v_body.append(c.T @ row[4:7])
    return t, np.array(poses), np.array(v_body)


def read_odometry(path):
    d = np.loadtxt(path, ndmin=2)
    t = d[:, 0].astype(np.int64)
    poses = []
    for row in d:
        T = np.eye(4)
        T[:3, :4] = row[1:13].reshape(3, 4)
        poses.append(np.linalg.inv(T))  # T_0_k
    return t, np.array(poses)


def match(t_gt, t_pred):
    idx = {int(t): i for i, t in enumerate(t_gt)}
    pairs = [(idx[int(t)], j) for j, t in enumerate(t_pred) if int(t) in idx]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


def segment_errors(T_gt_0k, T_pred_0k, lengths=range(100, 900, 100), step=4):
    dist = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(T_gt_0k[:, :3, 3], axis=0),
                                                           axis=1))])
    out = {}
    for length in lengths:
        errs = []
        for first in range(0, len(dist), step):
            last = np.searchsorted(dist, dist[first] + length, side="right")
            if last >= len(dist):
                break
            d_gt = np.linalg.inv(T_gt_0k[first]) @ T_gt_0k[last]
            d_pred = np.linalg.inv(T_pred_0k[first]) @ T_pred_0k[last]
            e = np.linalg.inv(d_pred) @ d_gt
            errs.append(np.linalg.norm(e[:3, 3]) / length)
        if errs:
            out[length] = 100.0 * np.mean(errs)
    return out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--gt", required=True, help="radar_poses.csv of the sequence")
    ap.add_argument("--run", required=True, help="output folder of `threedro run`")
    ap.add_argument("--sequence", required=True, help="sequence name (file stem)")
    ap.add_argument("--out", default=None, help="folder for the PNG files (default RUN/plots)")
    args = ap.parse_args(argv)
    out = args.out or os.path.join(args.run, "plots")
    os.makedirs(out, exist_ok=True)

    t_gt, T_enu_k, v_gt = read_gt(args.gt)
    runs = []
    for folder, label in VARIANTS:
        path = os.path.join(args.run, folder, args.sequence + ".txt")
        if os.path.exists(path):
            t_pred, T_0_k = read_odometry(path)
            gi, pj = match(t_gt, t_pred)
            if len(gi) >= 2:
                T_enu_pred = np.array([T_enu_k[gi[0]] @ T_0_k[j] for j in pj])
                runs.append((label, gi, T_enu_pred))
    if not runs:
        print("plot_run: no odometry file for %s in %s" % (args.sequence, args.run),
              file=sys.stderr)
        return 2

    origin = T_enu_k[0, :3, 3]
    dist = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(T_enu_k[:, :3, 3], axis=0),
                                                           axis=1))])
    fig, (ax_top, ax_z) = plt.subplots(1, 2, figsize=(13, 5.5))
    ax_top.plot(T_enu_k[:, 0, 3] - origin[0], T_enu_k[:, 1, 3] - origin[1], "k-", lw=2,
                label="ground truth")
    ax_z.plot(dist, T_enu_k[:, 2, 3] - origin[2], "k-", lw=2, label="ground truth")
    for label, gi, T in runs:
        ax_top.plot(T[:, 0, 3] - origin[0], T[:, 1, 3] - origin[1], lw=1, label=label)
        ax_z.plot(dist[gi], T[:, 2, 3] - origin[2], lw=1, label=label)
    ax_top.set(xlabel="east [m]", ylabel="north [m]", title="top view")
    ax_top.axis("equal")
    ax_z.set(xlabel="distance travelled [m]", ylabel="elevation [m]", title="elevation")
    for ax in (ax_top, ax_z):
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "trajectory.png"), dpi=120)
    plt.close(fig)

    vel_path = os.path.join(args.run, "velocities", args.sequence + ".csv")
    if os.path.exists(vel_path):
        v = np.loadtxt(vel_path, delimiter=",", skiprows=1, ndmin=2)
        t0 = t_gt[0]
        fig, axes = plt.subplots(3, 1, figsize=(12, 8), sharex=True)
        for k, name in enumerate(["v_x (forward)", "v_y (right)", "v_z (down)"]):
            axes[k].plot((t_gt - t0) * 1e-6, v_gt[:, k], "k-", lw=1.5, label="ground truth")
            axes[k].plot((v[:, 0] - t0) * 1e-6, v[:, 3 + k], lw=0.8, label="estimate")
            axes[k].set_ylabel(name + " [m/s]")
            axes[k].grid(True, alpha=0.3)
        axes[0].legend()
        axes[-1].set_xlabel("time [s]")
        fig.suptitle("radar-frame body velocity")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "velocity.png"), dpi=120)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, gi, T in runs:
        errs = segment_errors(T_enu_k[gi], T)
        if errs:
            ax.plot(list(errs.keys()), list(errs.values()), "o-", label=label)
    ax.set(xlabel="segment length [m]", ylabel="translation error [%]",
           title="KITTI error vs segment length (SE(3))")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "segments.png"), dpi=120)
    plt.close(fig)
    print("plot_run: wrote %s/{trajectory,velocity,segments}.png" % out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
