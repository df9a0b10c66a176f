#!/usr/bin/python3
"""The DRO reference's outputs in threedro's formats, its first-scan seed, and the side-by-side table.

Used by scripts/compare_reference.sh; standard library only, so that it runs (and is tested)
where the reference's own dependencies are absent.

  reference_io.py convert SEQ REF_VELOCITY_CSV REF_ODOMETRY_TXT OUT_DIR
      OUT_DIR/velocities/<seq>.csv  (scan_us,first_azimuth_us,last_azimuth_us,vx_mps,vy_mps,vz_mps)
      OUT_DIR/odometry_se2/<seq>.txt (t_us + the upper 3x4 of T_k_0)
  reference_io.py seed SEQ        the first scan's ground-truth planar body velocity "vx,vy"
  reference_io.py table RESULTS   the Markdown table of a results file (see cmd_table)
  reference_io.py radar-yaw-dmu SEQ OUT_CSV
      SEQ/imu/dmu_imu.csv with wz replaced by the rate about the radar's z (down) axis,
      C_radar_dmu.row(2) w_dmu, C_radar_dmu from calib (T_radar_lidar inv(T_applanix_lidar)
      T_applanix_dmu): the reference takes wz as that rate (as the real DMU's mount gives it)
      and reads no calibration, so a sequence whose DMU is mounted otherwise needs this

The reference writes one velocity row per scan with the scan's time in seconds and its first and
last azimuth times, and one pose row per scan stamped with the azimuth time closest to the scan
time. Both are paired with the sequence's radar files by index, the pairing checked by time, and
restamped with the file-name time that threedro and the Boreas devkit use.
"""
import csv
import math
import os
import re
import sys

# A reference row's time must be this close to its scan's file-name time [us]: its velocity row
# carries the time in seconds (float rounding), its pose row the nearest azimuth's time.
PAIRING_TOLERANCE_US = 2000


class InputError(Exception):
    pass


def scan_times_us(seq):
    radar = os.path.join(seq, "radar")
    if not os.path.isdir(radar):
        raise InputError(radar + ": no radar folder")
    stems = [f[:-4] for f in os.listdir(radar) if f.endswith(".png")]
    try:
        times = sorted(int(s) for s in stems)
    except ValueError as e:
        raise InputError(radar + ": a radar file is not named <t_us>.png (" + str(e) + ")")
    if not times:
        raise InputError(radar + ": no radar PNG")
    return times


def check_count(path, rows, times):
    if len(rows) != len(times):
        raise InputError("%s: %d rows for %d radar scans (the reference stopped early or the "
                         "output is not of this sequence)" % (path, len(rows), len(times)))


def check_time(path, line, t_us, scan_us):
    if abs(t_us - scan_us) > PAIRING_TOLERANCE_US:
        raise InputError("%s:%d: time %d us is %d us from its scan's time %d us" %
                         (path, line, t_us, t_us - scan_us, scan_us))


def read_reference_velocity(path, times):
    """Rows (scan_us, first_us, last_us, vx, vy) from the reference's velocity.csv."""
    out = []
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or not rows[0] or not rows[0][0].startswith("timestamp_scan"):
        raise InputError(path + ":1: not the reference's velocity.csv (header timestamp_scan ...)")
    body = rows[1:]
    check_count(path, body, times)
    for k, (row, scan_us) in enumerate(zip(body, times)):
        line = k + 2
        if len(row) != 5:
            raise InputError("%s:%d: %d fields, expected 5" % (path, line, len(row)))
        try:
            t_s, first, last, vx, vy = (float(x) for x in row)
        except ValueError:
            raise InputError("%s:%d: a field is not a number" % (path, line))
        if not all(math.isfinite(x) for x in (vx, vy)):
            raise InputError("%s:%d: non-finite velocity" % (path, line))
        check_time(path, line, round(t_s * 1e6), scan_us)
        first_us, last_us = int(round(first)), int(round(last))
        if last_us < first_us:
            raise InputError("%s:%d: last azimuth before the first" % (path, line))
        out.append((scan_us, first_us, last_us, vx, vy))
    return out


def read_reference_odometry(path, times):
    """Rows (scan_us, 12 floats) from the reference's odometry_result/<seq>.txt."""
    out = []
    with open(path) as f:
        lines = [l for l in f.read().splitlines() if l.strip()]
    check_count(path, lines, times)
    for k, (text, scan_us) in enumerate(zip(lines, times)):
        fields = text.split()
        if len(fields) != 13:
            raise InputError("%s:%d: %d fields, expected 13" % (path, k + 1, len(fields)))
        try:
            t_us = int(float(fields[0]))
            m = [float(x) for x in fields[1:]]
        except ValueError:
            raise InputError("%s:%d: a field is not a number" % (path, k + 1))
        if not all(math.isfinite(x) for x in m):
            raise InputError("%s:%d: non-finite pose" % (path, k + 1))
        check_time(path, k + 1, t_us, scan_us)
        out.append((scan_us, m))
    return out


def write_atomic(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def cmd_convert(seq, vel_csv, odom_txt, out_dir):
    name = os.path.basename(os.path.normpath(seq))
    times = scan_times_us(seq)
    vel = read_reference_velocity(vel_csv, times)
    odom = read_reference_odometry(odom_txt, times)
    v_text = "scan_us,first_azimuth_us,last_azimuth_us,vx_mps,vy_mps,vz_mps\n"
    for scan_us, first_us, last_us, vx, vy in vel:
        v_text += "%d,%d,%d,%.17g,%.17g,0\n" % (scan_us, first_us, last_us, vx, vy)
    o_text = "".join("%d %s\n" % (t, " ".join("%.17g" % x for x in m)) for t, m in odom)
    write_atomic(os.path.join(out_dir, "velocities", name + ".csv"), v_text)
    write_atomic(os.path.join(out_dir, "odometry_se2", name + ".txt"), o_text)


def body_velocity(row):
    """Planar body velocity (x, y) of a radar_poses.csv row: C_enu_sensor^T v_enu with
    C = Rx(roll) Ry(pitch) Rz(heading) in the devkit's elementary matrices (docs/conventions.md)."""
    vx, vy, vz = row[4], row[5], row[6]
    r, p, y = row[7], row[8], row[9]

    def mul(a, b):
        return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]

    rx = [[1, 0, 0], [0, math.cos(r), math.sin(r)], [0, -math.sin(r), math.cos(r)]]
    ry = [[math.cos(p), 0, -math.sin(p)], [0, 1, 0], [math.sin(p), 0, math.cos(p)]]
    rz = [[math.cos(y), math.sin(y), 0], [-math.sin(y), math.cos(y), 0], [0, 0, 1]]
    c = mul(mul(rx, ry), rz)
    v = (vx, vy, vz)
    return tuple(sum(c[k][i] * v[k] for k in range(3)) for i in range(2))


def cmd_seed(seq):
    path = os.path.join(seq, "applanix", "radar_poses.csv")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2 or len(rows[1]) < 10:
        raise InputError(path + ":2: no ground-truth row")
    try:
        row = [float(x) for x in rows[1]]
    except ValueError:
        raise InputError(path + ":2: a field is not a number")
    vx, vy = body_velocity(row)
    print("%.6f,%.6f" % (vx, vy))


def parse_evaluate(text, name):
    """From `threedro evaluate` output: the sequence's KITTI t [%] and r [deg/100 m] (None when it
    had no segment) and the velocity row (rmse xy, max xy, scans)."""
    kitti = None
    vel = None
    for line in text.splitlines():
        f = line.split()
        if not f:
            continue
        # KITTI row: sequence, route, "t / r" (paper form), t [%], r [deg/100m], segments, ...
        if f[0] == name and len(f) >= 8 and f[3] == "/" and kitti is None:
            try:
                kitti = (float(f[5]), float(f[6]))
            except ValueError:
                pass
        if f[0] == name and len(f) >= 10:
            try:
                nums = [float(x) for x in f[1:10]]
                vel = (nums[6], nums[7], int(nums[8]))
            except ValueError:
                pass
    return kitti, vel


def fmt(x, digits):
    return "n/a" if x is None else ("%." + str(digits) + "f") % x


def why_no_kitti(path):
    """Why an evaluation file has no KITTI row, from the evaluate's stderr kept beside it."""
    if path == "-":
        return "n/a"
    err = ""
    if os.path.isfile(path + ".err"):
        with open(path + ".err") as g:
            err = g.read()
    m = re.search(r"ground-truth path is ([0-9.]+) m long", err)
    if m:
        return "n/a (path %.0f m < 100 m)" % float(m.group(1))
    return "n/a (see %s.err)" % path


def cmd_table(results):
    """RESULTS: tab-separated rows `seq  method  note  cpu_seconds_per_scan  se2_file  se3_file`
    (se2_file '-': the method was not run, the note says why), the files holding `threedro evaluate` outputs (SE(2) with --velocity, or the velocity alone
    when no KITTI segment fits; SE(3) odometry only, or '-' for none), each with its stderr in
    <file>.err."""
    out = ["| case | method | planar velocity RMSE at mid-scan [m/s] | largest per-scan "
           "error [m/s] | SE(2) t [%] / r [deg/100 m] | SE(3) t [%] / r [deg/100 m] | CPU s/scan | "
           "note |", "|---|---|---|---|---|---|---|---|"]
    with open(results) as f:
        rows = [l.rstrip("\n").split("\t") for l in f if l.strip()]
    for k, r in enumerate(rows):
        if len(r) != 6:
            raise InputError("%s:%d: %d fields, expected 6" % (results, k + 1, len(r)))
        seq, method, note, sps, se2_file, se3_file = r
        # Cases often share a sequence name: label each by its folder too.
        label = "/".join(os.path.normpath(seq).split(os.sep)[-2:])
        if se2_file == "-":  # not run
            out.append("| %s | %s | n/a | n/a | n/a | n/a | n/a | %s |" % (label, method, note))
            continue

        def read(p):
            if p == "-" or not os.path.isfile(p):
                return ""
            with open(p) as g:
                return g.read()

        name = os.path.basename(os.path.normpath(seq))
        k2, vel = parse_evaluate(read(se2_file), name)
        k3, _ = parse_evaluate(read(se3_file), name)
        if vel is None:
            raise InputError("%s: no velocity row for %s" % (se2_file, name))
        try:
            sps = float(sps)
        except ValueError:
            raise InputError("%s:%d: seconds per scan '%s' is not a number" % (results, k + 1, sps))
        d2 = why_no_kitti(se2_file) if k2 is None else "%.2f / %.2f" % k2
        d3 = why_no_kitti(se3_file) if k3 is None else "%.2f / %.2f" % k3
        out.append("| %s | %s | %.4f | %.3f | %s | %s | %s | %s |" %
                   (label, method, vel[0], vel[1], d2, d3, fmt(sps, 3 if sps < 1 else 1), note))
    print("\n".join(out))


def read_transform(path):
    """A 4x4 calib/*.txt matrix (whitespace separated) as a list of rows."""
    try:
        with open(path) as f:
            rows = [[float(x) for x in line.split()] for line in f if line.strip()]
    except ValueError:
        raise InputError(path + ": a field is not a number")
    if len(rows) != 4 or any(len(r) != 4 for r in rows):
        raise InputError(path + ": not a 4x4 matrix")
    return rows


def rotation_inverse(m):
    """The rotation block of an inverted rigid transform: its transpose."""
    return [[m[c][r] for c in range(3)] for r in range(3)]


def matmul3(a, b):
    return [[sum(a[r][k] * b[k][c] for k in range(3)) for c in range(3)] for r in range(3)]


def cmd_radar_yaw_dmu(seq, out_csv):
    calib = os.path.join(seq, "calib")
    T_radar_lidar = read_transform(os.path.join(calib, "T_radar_lidar.txt"))
    T_applanix_lidar = read_transform(os.path.join(calib, "T_applanix_lidar.txt"))
    T_applanix_dmu = read_transform(os.path.join(calib, "T_applanix_dmu.txt"))
    C = matmul3(matmul3([r[:3] for r in T_radar_lidar[:3]],
                        rotation_inverse(T_applanix_lidar)), [r[:3] for r in T_applanix_dmu[:3]])
    z = C[2]
    src = os.path.join(seq, "imu", "dmu_imu.csv")
    out = []
    with open(src) as f:
        lines = f.read().splitlines()
    if not lines:
        raise InputError(src + ": empty")
    out.append(lines[0])
    for k, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split(",")
        if len(fields) < 7:
            raise InputError("%s:%d: %d fields, expected 7" % (src, k, len(fields)))
        try:
            w = [float(x) for x in fields[1:4]]
        except ValueError:
            raise InputError("%s:%d: a gyro field is not a number" % (src, k))
        fields[3] = "%.17g" % (z[0] * w[0] + z[1] * w[1] + z[2] * w[2])
        out.append(",".join(fields))
    write_atomic(out_csv, "\n".join(out) + "\n")


def main(argv):
    try:
        if len(argv) == 6 and argv[1] == "convert":
            cmd_convert(*argv[2:])
        elif len(argv) == 3 and argv[1] == "seed":
            cmd_seed(argv[2])
        elif len(argv) == 3 and argv[1] == "table":
            cmd_table(argv[2])
        elif len(argv) == 4 and argv[1] == "radar-yaw-dmu":
            cmd_radar_yaw_dmu(argv[2], argv[3])
        else:
            sys.stderr.write(__doc__)
            return 2
    except (InputError, OSError) as e:
        sys.stderr.write("reference_io.py: %s\n" % e)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
