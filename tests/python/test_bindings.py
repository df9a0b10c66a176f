"""The threedro Python module against the CLI: velocities bit for bit, numpy views without
copies, errors as Python exceptions carrying the C++ message. Run by ctest (tests/CMakeLists.txt)
with PYTHONPATH at the built module and THREEDRO_BIN at the CLI."""
import csv
import os
import re
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import threedro

BIN = os.environ["THREEDRO_BIN"]


class Bindings(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.seq_dir = os.path.join(cls.tmp.name, "boreas-2025-01-01-00-00")
        scans, imu = threedro.simulate(cls.seq_dir, route="straight", duration_s=3.0)
        assert scans >= 10 and imu > 0
        cls.out = os.path.join(cls.tmp.name, "run")
        subprocess.run([BIN, "run", "--sequence", cls.seq_dir, "--out", cls.out,
                        "--progress=false"], check=True, capture_output=True)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def cli_velocities(self):
        path = os.path.join(self.out, "velocities", "boreas-2025-01-01-00-00.csv")
        with open(path) as f:
            rows = [r for r in csv.reader(f) if r and r[0][0].isdigit()]
        return [(int(r[0]), float(r[3]), float(r[4])) for r in rows]

    def test_velocities_equal_the_cli_bit_for_bit(self):
        seq = threedro.read_sequence(self.seq_dir)
        odometry = threedro.Odometry.for_sequence(seq)
        streamed = []
        for item in seq:
            streamed += odometry.add(item)
        streamed += odometry.finish()
        cli = self.cli_velocities()
        self.assertEqual(len(streamed), len(seq))
        self.assertEqual(len(cli), len(streamed))
        for r, (t_us, vx, vy) in zip(streamed, cli):
            self.assertEqual(r.stamp_us, t_us)
            self.assertEqual(r.v_mps[0], vx)  # exact: the CSV holds the shortest round trip
            self.assertEqual(r.v_mps[1], vy)
        t_us, T = odometry.trajectory()
        self.assertEqual(T.shape, (len(seq), 4, 4))
        cli_se3 = np.loadtxt(os.path.join(self.out, "odometry", "boreas-2025-01-01-00-00.txt"))
        np.testing.assert_array_equal(T[:, :3, :].reshape(len(seq), 12), cli_se3[:, 1:])
        np.testing.assert_array_equal(t_us, cli_se3[:, 0].astype(np.int64))

    def test_scan_arrays_are_views_not_copies(self):
        seq = threedro.read_sequence(self.seq_dir)
        scan = seq.scan(0)
        power = scan.power
        self.assertEqual(power.dtype, np.uint8)
        self.assertEqual(power.shape[0], len(scan.azimuth_times_us))
        self.assertFalse(power.flags.owndata)
        # Two reads are the same memory, and a write through one shows in the scan.
        self.assertEqual(power.__array_interface__["data"][0],
                         scan.power.__array_interface__["data"][0])
        power[0, 0] = 7
        self.assertEqual(scan.power[0, 0], 7)
        # A scan built from numpy arrays runs too.
        built = threedro.RadarScan(scan.stamp_us, scan.azimuth_times_us, scan.azimuths_rad,
                                   scan.power, scan.resolution_m, scan.range_offset_m,
                                   chirp_up=scan.byte10 == 255)
        self.assertTrue(built.has_doppler)
        np.testing.assert_array_equal(built.power, scan.power)

    def test_errors_are_python_exceptions_with_the_cpp_message(self):
        with self.assertRaisesRegex(ValueError, "no_such_key"):
            threedro.Odometry(set={"direct.no_such_key": "1"})
        missing = os.path.join(self.tmp.name, "missing-seq")
        with self.assertRaisesRegex(RuntimeError, "missing-seq"):
            threedro.read_sequence(missing)
        seq = threedro.read_sequence(self.seq_dir)
        odometry = threedro.Odometry.for_sequence(seq)
        items = iter(seq)
        for item in items:
            odometry.add(item)
            if isinstance(item, threedro.RadarScan):
                break
        with self.assertRaisesRegex(RuntimeError, "does not follow"):
            odometry.add_scan(seq.scan(0))
        with self.assertRaises(IndexError):
            seq.scan(len(seq))
        with self.assertRaisesRegex(RuntimeError, "segment|short|fewer"):
            threedro.evaluate(os.path.join(self.out, "odometry_se2"), self.tmp.name)


def files_below(root):
    """Every file below root, by its relative path, with its bytes."""
    out = {}
    for d, _, names in os.walk(root):
        for n in names:
            path = os.path.join(d, n)
            with open(path, "rb") as f:
                out[os.path.relpath(path, root)] = f.read()
    return out


class Simulate(unittest.TestCase):
    """threedro.simulate against `threedro simulate`: the keywords are the CLI's flags."""

    SHORT = dict(route="loop", start_s=12.0, duration_s=0.75, max_range_m=40.0)
    SHORT_FLAGS = ["--route", "loop", "--start_s", "12", "--duration_s", "0.75",
                   "--max_range_m", "40", "--progress=false"]

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_road_realism_in_the_canyon_equals_the_cli_bit_for_bit(self):
        scans, imu = threedro.simulate(self.path("py"), realism="road", scene="urban_canyon",
                                       range_sidelobes=False, **self.SHORT)
        self.assertEqual(scans, 3)
        self.assertGreater(imu, 0)
        subprocess.run([BIN, "simulate", "--out", self.path("cli"), "--realism", "road",
                        "--scene", "urban_canyon", "--range_sidelobes=false"] + self.SHORT_FLAGS,
                       check=True, capture_output=True)
        py, cli = files_below(self.path("py")), files_below(self.path("cli"))
        self.assertEqual(sorted(py), sorted(cli))
        for rel in py:
            self.assertTrue(py[rel] == cli[rel], rel + " differs")
        # The keywords reached the scans: without them the scans differ.
        threedro.simulate(self.path("plain"), scene="urban_canyon", **self.SHORT)
        plain = files_below(self.path("plain"))
        self.assertEqual(sorted(rel for rel in py if py[rel] != plain[rel]),
                         sorted(rel for rel in py if rel.startswith("radar" + os.sep)))

    def test_every_cli_flag_is_a_keyword_of_its_type(self):
        help_text = subprocess.run([BIN, "simulate", "--help"], capture_output=True,
                                   text=True).stdout
        flags = set(re.findall(r"^  --(\w+) \(", help_text, re.M))
        self.assertIn("near_floor_range_m", flags)
        flags -= {"out", "progress"}  # out_dir is the argument; no progress bar in Python
        for flag in sorted(flags):
            keyword = "trajectory_csv" if flag == "trajectory" else flag
            with self.assertRaisesRegex(TypeError, "simulate\\(\\): " + keyword + " must be ",
                                        msg=flag):
                threedro.simulate(self.path("x"), **{keyword: object()})

    def test_a_bad_keyword_name_or_value_raises_with_the_message(self):
        with self.assertRaisesRegex(TypeError, "unexpected keyword argument 'no_such_option'"):
            threedro.simulate(self.path("x"), no_such_option=1, **self.SHORT)
        with self.assertRaisesRegex(TypeError, "facade_texture must be a bool"):
            threedro.simulate(self.path("x"), facade_texture=1, **self.SHORT)
        with self.assertRaisesRegex(ValueError, "--realism must be none or road, got 'city'"):
            threedro.simulate(self.path("x"), realism="city", **self.SHORT)
        with self.assertRaisesRegex(ValueError, "unknown scene 'moon'"):
            threedro.simulate(self.path("x"), scene="moon", **self.SHORT)
        with self.assertRaisesRegex(ValueError, "--sensor_errors must be none or dataset"):
            threedro.simulate(self.path("x"), sensor_errors="road", **self.SHORT)
        with self.assertRaisesRegex(ValueError, "--near_floor_db must be a finite number"):
            threedro.simulate(self.path("x"), near_floor_db=float("nan"), **self.SHORT)
        self.assertFalse(os.path.exists(self.path("x")))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
