"""The dyra Python module against the dyra program: the same config gives the same JSON values, bit
for bit; models built from numpy arrays give the config's numbers; errors are Python exceptions with
the CLI's messages. Run by ctest with PYTHONPATH at the module and DYRA_CLI, DYRA_SOURCE_DIR set."""

import contextlib
import json
import math
import os
import subprocess
import tempfile
import threading
import _thread
import time
import unittest

import numpy as np

import dyra

CLI = os.environ["DYRA_CLI"]
SOURCE = os.environ["DYRA_SOURCE_DIR"]


def config_path(name):
    return os.path.join(SOURCE, "configs", name + ".toml")


def cli_json(*args):
    out = subprocess.run([CLI, *args, "--json"], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


@contextlib.contextmanager
def scratch_file(name, text):
    """A scratch directory holding one file `name` with `text`: yields (directory, path)."""
    with tempfile.TemporaryDirectory() as scratch:
        path = os.path.join(scratch, name)
        with open(path, "w") as f:
            f.write(text)
        yield scratch, path


def same(python_value, json_value):
    """The CLI writes inf as "inf" and nan as null; everything else must be equal exactly."""
    if isinstance(python_value, float) and math.isinf(python_value):
        return json_value == ("inf" if python_value > 0 else "-inf")
    if isinstance(python_value, float) and math.isnan(python_value):
        return json_value is None
    if isinstance(python_value, np.ndarray):
        return same(python_value.tolist(), json_value)
    if isinstance(python_value, list):
        return isinstance(json_value, list) and len(python_value) == len(json_value) and all(
            same(a, b) for a, b in zip(python_value, json_value))
    if isinstance(python_value, dict):
        return all(k not in json_value or k in VOLATILE or same(v, json_value[k]) for k, v in python_value.items())
    return python_value == json_value


# Timing and work counters depend on scheduling, and the module does not know the CLI's file name.
VOLATILE = {"seconds", "threads", "certified", "norms_computed", "refine_seconds", "evaluations"}


class MatchesTheCli(unittest.TestCase):
    def compare(self, ours, theirs, required, spelled=()):
        """Every key both hold is equal, except those naming an option as each front end spells it."""
        for key in spelled:
            self.assertNotEqual(ours[key], theirs[key])
        for key in required:
            self.assertIn(key, ours)
            self.assertIn(key, theirs)
        common = [k for k in ours if k in theirs and k not in VOLATILE and k not in spelled]
        self.assertGreaterEqual(len(common), len(required))
        for key in common:
            self.assertTrue(same(ours[key], theirs[key]), f"{key}: module {ours[key]!r}, CLI {theirs[key]!r}")

    def test_gamma(self):
        for name in ("elbow_aid", "elbow_sid", "lft_spring"):
            config = dyra.load_config(config_path(name))
            ours = dyra.gamma(config, samples=3000, threads=2)
            theirs = cli_json("gamma", "--config", config_path(name), "--samples", "3000")
            self.compare(ours, theirs, ["gamma_hat", "worst_index", "unstable", "peak_frequency", "q_bound",
                                        "samples", "status", "config_hash"])

    def test_bracket(self):
        config = dyra.load_config(config_path("elbow_aid"))
        ours = dyra.bracket(config, samples=3000)
        theirs = cli_json("gamma", "--bracket", "--config", config_path("elbow_aid"), "--samples", "3000")
        self.compare(ours, theirs, ["gamma_lower", "gamma_hat", "gamma_upper", "q_bound_certified"])
        self.assertEqual(set(ours), set(theirs))  # one report: every key of dyra gamma --bracket --json
        self.assertEqual(set(ours["certify"]), set(theirs["certify"]))

    def test_certify_and_refine(self):
        config = dyra.load_config(config_path("lft_spring"))
        ours = dyra.certify(config)
        theirs = cli_json("certify", "--config", config_path("lft_spring"))
        self.assertEqual(ours["gamma_upper"], theirs["gamma_upper"])
        self.assertEqual(ours["status"], theirs["status"])
        self.assertEqual(ours["scalings"], theirs["scalings"])
        self.assertEqual(list(ours["scalings"]), ["d_stiffness", "d_actuator"])
        self.assertEqual(set(ours), set(theirs))  # one report: every key of dyra certify --json
        ours = dyra.refine(config, samples=3000)
        theirs = cli_json("refine", "--config", config_path("lft_spring"), "--samples", "3000")
        self.compare(ours, theirs, ["gamma_lower", "gamma_mc", "destabilizing", "delta"])

    def test_bounds(self):
        model = os.path.join(SOURCE, "models", "elbow.toml")
        estimate = "AID:" + os.path.join(SOURCE, "models", "elbow_aid_estimate.toml")
        ours = dyra.bounds(model, estimate, v_max=5.1, points=4096)
        theirs = cli_json("bounds", "--model", model, "--estimate", estimate, "--vmax", "5.1", "--points", "4096")
        self.compare(ours, theirs, ["alpha_M", "alpha_Psi", "M_u", "alpha0", "alpha1", "tightest", "tightest_minv",
                                    "model_hash", "inner_loop", "command", "Kd", "certifiable"], spelled=["v_max_source"])
        self.assertEqual(set(ours), set(theirs))  # one report: every key of dyra bounds --json
        self.assertEqual((ours["v_max_source"], theirs["v_max_source"]), ("v_max", "--vmax"))
        with self.assertRaisesRegex(dyra.ConfigError, "psi_method 'loose': expected"):
            dyra.bounds(model, estimate, psi_method="loose")
        # The proven bounds: the same numbers as dyra bounds --proven on, above the searched ones.
        ours = dyra.bounds(model, estimate, v_max=5.1, points=4096, proven="on", proven_boxes=3000)
        theirs = cli_json("bounds", "--model", model, "--estimate", estimate, "--vmax", "5.1", "--points", "4096",
                          "--proven", "on", "--proven-boxes", "3000")
        self.compare(ours, theirs, ["proven", "radii_source", "proven_run"], spelled=["v_max_source"])
        self.assertGreaterEqual(ours["proven"]["alpha_M"]["proven"], ours["alpha_M"]["value"])
        self.assertEqual(ours["radii_source"], "proven")
        trajectory = os.path.join(SOURCE, "models", "elbow_trajectory.toml")
        with self.assertRaisesRegex(dyra.ConfigError, "v_max and trajectory: give one"):
            dyra.bounds(model, estimate, v_max=5.1, trajectory=trajectory)
        with self.assertRaisesRegex(dyra.ConfigError, "psi_joints: joint 3 outside 1..2"):
            dyra.bounds(model, "SID", psi_joints=[3])

    def test_bounds_of_a_urdf_chain(self):
        urdf = os.path.join(SOURCE, "models", "panda.urdf")
        overlay = os.path.join(SOURCE, "models", "panda_overlay.toml")
        with self.assertRaisesRegex(dyra.ConfigError, "2 moving chains, ending at 'panda_leftfinger'"):
            dyra.bounds(urdf, "PFL")
        ours = dyra.bounds(urdf, "SID", tip="panda_hand", freeze={"panda_finger_joint1": 0.01}, points=256, starts=1)
        theirs = cli_json("bounds", "--model", urdf, "--estimate", "SID", "--tip", "panda_hand", "--freeze",
                          "panda_finger_joint1=0.01", "--points", "256", "--starts", "1")
        self.compare(ours, theirs, ["alpha_M", "alpha_Psi", "M_u", "v_max", "psi_method"])
        self.assertEqual(ours["psi_method"], "tightest-minv")
        self.assertEqual(ours["v_max"], theirs["v_max"])  # both from the URDF's velocity limits
        self.assertGreater(ours["alpha_M"]["value"], dyra.bounds(overlay, "SID", points=256, starts=1)["alpha_M"]["value"])

    def test_controller(self):
        q = os.path.join(SOURCE, "results", "design_elbow_q.toml")
        config = dyra.load_config(config_path("elbow_aid"), ["sampling.samples=3000"])
        for ts in (None, 0.002):
            ours = dyra.controller(config, q, ts=ts)
            theirs = cli_json("controller", "--config", config_path("elbow_aid"), "--set", "sampling.samples=3000",
                              "--q", q, *(["--ts", str(ts)] if ts else []))
            self.compare(ours, theirs, ["q_norm", "gamma_upper", "loop_norm_upper", "gamma_hat", "certified",
                                        "certified_for_radii", "in_probabilistic_set", "realization"])
            self.assertEqual(set(ours), set(theirs))
            self.assertEqual("discrete_realization" in ours, ts is not None)
        with self.assertRaisesRegex(dyra.ConfigError, "ts 5: expected a sampling time"):
            dyra.controller(config, q, ts=5.0)

    def test_margin(self):
        config = dyra.load_config(config_path("lft_spring"))
        ours = dyra.margin(config, "uncertainty.scale")
        theirs = cli_json("margin", "--config", config_path("lft_spring"), "--axis", "uncertainty.scale")
        self.compare(ours, theirs, ["status", "lower", "upper", "lower_certified", "witness_bounds", "margin",
                                    "eval_overrides", "lower_certificate_value", "searches"])
        self.assertEqual(set(ours), set(theirs))  # one report: every key of dyra margin --json
        self.assertLessEqual(ours["lower"], 2.0)
        self.assertGreaterEqual(ours["upper"], 2.0)
        self.assertFalse(dyra.eval(config.with_value("uncertainty.scale", ours["upper"]), ours["witness"])["stable"])

    def test_simulate_a_network_q_and_an_online_learner(self):
        args = dict(model=os.path.join(SOURCE, "models", "elbow.toml"),
                    estimate="AID:" + os.path.join(SOURCE, "models", "elbow_aid_estimate.toml"),
                    trajectory=os.path.join(SOURCE, "models", "elbow_trajectory_c.toml"))
        config = dyra.load_config(config_path("elbow_aid"))
        net = os.path.join(SOURCE, "results", "design_elbow_network_q.toml")
        ours = dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], duration=2.0, q=net)
        theirs = cli_json("simulate", "--config", config_path("elbow_aid"), "--model", args["model"], "--estimate",
                          args["estimate"], "--trajectory", args["trajectory"], "--duration", "2", "--q", net)
        self.compare(ours, theirs, ["error_l2", "controller_mode", "q_norm"])
        self.assertEqual(ours["network"], theirs["network"])
        learner = dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], duration=2.0,
                                learner="fxlms", tank_gain=69.8, tank_budget=1e-4)
        self.assertEqual(learner["controller_mode"], "J continuous, an online learner sampled behind a gain tank")
        self.assertLessEqual(learner["tank"]["worst_excess"], 1e-12)
        with self.assertRaisesRegex(dyra.ConfigError, "learner_rate"):
            dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], learner="fxlms",
                          learner_rate=3.0)

    def test_simulate(self):
        args = dict(model=os.path.join(SOURCE, "models", "elbow.toml"),
                    estimate="AID:" + os.path.join(SOURCE, "models", "elbow_aid_estimate.toml"),
                    trajectory=os.path.join(SOURCE, "models", "elbow_trajectory.toml"))
        config = dyra.load_config(config_path("elbow_aid"))
        ours = dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], duration=2.0)
        theirs = cli_json("simulate", "--config", config_path("elbow_aid"), "--model", args["model"], "--estimate",
                          args["estimate"], "--trajectory", args["trajectory"], "--duration", "2")
        self.compare(ours, theirs, ["error_l2", "error_peak", "max_speed", "max_torque", "verdict", "steps",
                                    "trajectory_hash", "model_hash", "payload"])
        # One report: the same keys, and the time series besides.
        self.assertEqual(set(ours) - {"series"}, set(theirs))
        series = ours["series"]
        self.assertEqual(series.shape[1], 1 + 5 * 2)
        self.assertAlmostEqual(series[-1, 0], 2.0)
        with self.assertRaisesRegex(dyra.ConfigError, "q0 .0,0,0.: 3 values; expected 2"):
            dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], q0=np.zeros(3))
        # The initial velocity, in rad/s as the CLI's --qdot0, and both in the report.
        moving = dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], duration=0.5,
                               q0=np.array([1.0, -0.5]), qdot0=np.array([0.2, 0.0]))
        cli = cli_json("simulate", "--config", config_path("elbow_aid"), "--model", args["model"], "--estimate",
                       args["estimate"], "--trajectory", args["trajectory"], "--duration", "0.5", "--q0", "1,-0.5",
                       "--qdot0", "0.2,0")
        self.compare(moving, cli, ["error_l2", "error_peak", "verdict", "steps"])
        # MuJoCo as the engine: the same keyword as --engine, the same run as the CLI's.
        in_mujoco = dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], duration=0.5,
                                  engine="mujoco")
        cli = cli_json("simulate", "--config", config_path("elbow_aid"), "--model", args["model"], "--estimate",
                       args["estimate"], "--trajectory", args["trajectory"], "--duration", "0.5", "--engine", "mujoco")
        self.compare(in_mujoco, cli, ["error_l2", "error_peak", "verdict", "steps", "engine"])
        self.assertTrue(in_mujoco["engine"].startswith("mujoco 2.2.2"))
        self.assertAlmostEqual(in_mujoco["error_l2"], dyra.simulate(config, args["model"], args["estimate"],
                                                                    args["trajectory"], duration=0.5)["error_l2"],
                               delta=1e-5 * in_mujoco["error_l2"])  # dyra at its default rtol 1e-6
        # The gain tank: the same keyword as --tank-gain, the same report.
        tanked = dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], duration=0.5,
                               tank_gain=5.0, tank_budget=1e-3)
        cli = cli_json("simulate", "--config", config_path("elbow_aid"), "--model", args["model"], "--estimate",
                       args["estimate"], "--trajectory", args["trajectory"], "--duration", "0.5", "--tank-gain", "5",
                       "--tank-budget", "0.001")
        self.compare(tanked, cli, ["error_l2", "verdict", "steps", "controller_mode"])
        self.assertEqual(tanked["tank"], cli["tank"])
        with self.assertRaisesRegex(dyra.ConfigError, "engine 'bullet'"):
            dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], engine="bullet")
        np.testing.assert_array_equal(moving["qdot0"], [0.2, 0.0])
        np.testing.assert_array_equal(moving["q0"], [1.0, -0.5])
        # The CLI's options are the module's keywords (one list): degrees, outputs, the flags.
        with tempfile.TemporaryDirectory() as scratch:
            csv_path = os.path.join(scratch, "run.csv")
            degrees = dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], duration=0.5,
                                    q0_deg=[57.29577951308232, -28.64788975654116], joint_limits=False, out=csv_path)
            self.assertAlmostEqual(degrees["q0"][0], 1.0, places=15)
            self.assertEqual(degrees["out"], csv_path)
            with open(csv_path) as f:
                self.assertIn("t,joint,q,qdot,q_d,error,tau", f.read())
            with self.assertRaisesRegex(dyra.ConfigError, "out .*exists"):
                dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], out=csv_path)
        with self.assertRaisesRegex(dyra.ConfigError, "q0 and q0_deg: give one"):
            dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], q0=[0, 0], q0_deg=[0, 0])
        with self.assertRaisesRegex(TypeError, "unexpected keyword argument 'duraton'; expected one of model,"):
            dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], duraton=1.0)
        with self.assertRaisesRegex(TypeError, "argument 'ts': 'fast' is not a float"):
            dyra.simulate(config, args["model"], args["estimate"], args["trajectory"], ts="fast")

    def test_design(self):
        source = lambda *parts: os.path.join(SOURCE, *parts)
        text = (f'[design]\nname = "python"\nconfig = "{source("configs", "p560.toml")}"\ngamma = 0.1137\n'
                'order = 0\nbudget = 6\nstarts = 2\ntrain_payloads = [0.6, 1.4]\ntest_payloads = [1.0]\n'
                f'[scenario]\nmodel = "{source("models", "p560.toml")}"\nestimate = "payload:min=0.5,max=1.5"\n'
                f'trajectory = "{source("models", "p560_trajectory.toml")}"\nduration = 0.5\n')
        with scratch_file("design.toml", text) as (scratch, path):
            calls = []
            ours = dyra.design(path, threads=1, progress=lambda *args: calls.append(args))
            self.assertTrue(calls)
            self.assertTrue(all(rho == 0 and 0 < evaluations <= budget == 6 for rho, evaluations, budget, _ in calls))
            theirs = cli_json("design", "--config", path, "--threads", "2", "--quiet")
            self.compare(ours, theirs, ["design_hash", "config_hash", "gamma_source", "order", "budget", "chosen"])
            self.assertEqual(len(ours["designs"]), 1)
            for key, value in ours["designs"][0].items():
                if key not in VOLATILE:
                    self.assertTrue(same(value, theirs["designs"][0][key]), key)
            self.assertEqual(ours["chosen"], 0)
            self.assertIn("fnv1a", ours["q_file_text"])
            q_path = os.path.join(scratch, "q.toml")
            with open(q_path, "w") as f:
                f.write(ours["q_file_text"])
            config = dyra.load_config(source("configs", "p560.toml"))
            rerun = dyra.simulate(config, source("models", "p560.toml"), "payload:min=0.5,max=1.5",
                                  source("models", "p560_trajectory.toml"), q=q_path, payload=1.0, duration=0.5)
            design = ours["designs"][0]["test_error_design"]
            self.assertAlmostEqual(rerun["error_l2"], design, delta=1e-12 * design)
            with self.assertRaisesRegex(dyra.ConfigError, "--method annealing: expected"):
                dyra.design(path, method="annealing")
            # out_q and out as the CLI's --out-q and --out, from the same run.
            py_q, py_csv = os.path.join(scratch, "py_q.toml"), os.path.join(scratch, "py.csv")
            written = dyra.design(path, threads=1, out_q=py_q, out=py_csv)
            with open(py_q) as f:
                self.assertEqual(f.read(), written["q_file_text"])
            self.assertTrue(os.path.exists(py_csv) and not os.path.exists(py_csv + ".partial"))

    def test_study(self):
        source = lambda *parts: os.path.join(SOURCE, *parts)
        text = (f'[study]\nname = "python"\nconfig = "{config_path("elbow_aid")}"\ngamma = 0.0071657\n'
                'thresholds = [0.5, 1000.0]\nruns_per_threshold = 2\n'
                f'[scenario]\nmodel = "{source("models", "elbow.toml")}"\n'
                f'estimate = "AID:{source("models", "elbow_aid_estimate.toml")}"\n'
                f'trajectory = "{source("models", "elbow_trajectory.toml")}"\nduration = 1.0\n')
        with scratch_file("study.toml", text) as (scratch, path):
            calls = []
            ours = dyra.study(path, threads=1, progress=lambda done, total: calls.append((done, total)))
            self.assertEqual(calls[-1], (4, 4))
            self.assertEqual([done for done, _ in calls], sorted(done for done, _ in calls))
            csv_path = os.path.join(scratch, "study.csv")
            theirs = cli_json("qstudy", "--config", path, "--threads", "2", "--quiet", "--out", csv_path)
            self.compare(ours, theirs, ["study_hash", "runs", "nominal_error_l2", "inside", "outside",
                                        "first_unstable_loop_norm"])
            self.assertEqual(ours["runs"], 4)
            with open(csv_path) as f:
                cli_rows = [line for line in f if not line.startswith("# dyra")]
            ours_rows = [line + "\n" for line in ours["csv"].splitlines() if not line.startswith("# dyra")]
            self.assertEqual(ours_rows, cli_rows)
            # The CLI's outputs are the module's keywords too (one option list, one run).
            py_csv, best_q = os.path.join(scratch, "py.csv"), os.path.join(scratch, "best.toml")
            written = dyra.study(path, threads=1, out=py_csv, best_q=best_q)
            with open(py_csv) as f:
                self.assertEqual([line for line in f if not line.startswith("# dyra")], cli_rows)
            self.assertFalse(os.path.exists(py_csv + ".partial"))  # removed once complete
            self.assertEqual(os.path.exists(best_q), written["best_q_text"] is not None)
            with self.assertRaisesRegex(dyra.ConfigError, "out .*exists"):
                dyra.study(path, out=py_csv)

    def test_eval_of_the_worst_sample(self):
        config = dyra.load_config(config_path("elbow_aid"))
        g = dyra.gamma(config, samples=2000)
        e = dyra.eval(config, g["worst_delta"])
        self.assertTrue(e["stable"])
        self.assertEqual(e["hinf"], g["gamma_hat"])
        self.assertEqual(len(e["block_norms"]), 2)


    def test_eval_is_the_cli_eval_with_its_block_checks(self):
        # One library call for both (issue 39 item 1): the same keys and values as dyra eval --json,
        # within_bounds included; a Delta off its blocks or not finite is refused as the CLI refuses
        # its file (issue 37 item 6: Python returned another norm, or status "failed").
        config = dyra.load_config(config_path("elbow_aid"))
        delta = 1.2 * np.asarray(dyra.gamma(config, samples=500)["worst_delta"])  # outside the balls
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "delta.txt")
            with open(path, "w") as f:
                f.write("".join(" ".join(repr(float(v)) for v in row) + "\n" for row in delta))
            theirs = cli_json("eval", "--config", config_path("elbow_aid"), "--delta", path)
        ours = dyra.eval(config, delta)
        for key in ("hinf", "peak_frequency", "stable", "well_posed", "status", "spectral_abscissa", "block_norms",
                    "within_bounds", "config", "config_hash"):
            self.assertIn(key, theirs)
            self.assertEqual(ours[key], theirs[key], key)
        self.assertFalse(ours["within_bounds"])
        outside = delta.copy()
        outside[0, -1] = 0.5  # row of Delta_M, column of Delta_Psi
        with self.assertRaisesRegex(ValueError, "outside the blocks"):
            dyra.eval(config, outside)
        outside[0, -1] = float("nan")
        with self.assertRaisesRegex(ValueError, "not finite"):
            dyra.eval(config, outside)


class ModelsFromArrays(unittest.TestCase):
    def spring(self, scale=1.0, blocks=None, **extra):
        return dyra.Model(
            A11=np.array([[0.0, 1.0], [-1.0, -0.2]]), B11=np.array([[0.0, 0.0], [-1.0, 1.0]]),
            B13=np.array([[0.0], [1.0]]), C11=np.array([[1.0, 0.0], [0.0, 0.0]]),
            D13=np.array([[0.0], [1.0]]), C31=np.eye(2),
            blocks=blocks or [("stiffness", 1, 1, 0.5 * scale), ("actuator", 1, 1, 0.5 * scale)],
            K_A=np.array([[-20.0]]), K_B=np.array([[0.0, 20.0]]), K_C=np.array([[-1.0]]),
            K_D=np.array([[-2.0, 0.0]]), **extra)

    def test_blocks_and_loops_are_held_to_the_config_readers_rules(self):
        # dyra.Model accepted what a config refuses (issue 37 item 6), and then eval said
        # well_posed: True with a NaN norm for an ill-posed D11.
        with self.assertRaisesRegex(ValueError, "name \"stiff ness\": expected letters, digits and _"):
            self.spring(blocks=[("stiff ness", 1, 1, 0.5), ("actuator", 1, 1, 0.5)])
        with self.assertRaisesRegex(ValueError, "block 1 has it too"):
            self.spring(blocks=[("a", 1, 1, 0.5), ("a", 1, 1, 0.5)])
        with self.assertRaisesRegex(ValueError, "expected 1..64 rows and columns"):
            dyra.Model(A11=-np.eye(1), B11=np.zeros((1, 65)), B13=np.ones((1, 1)), C11=np.zeros((65, 1)),
                       C31=np.eye(1), blocks=[("big", 65, 65, 0.1)], K_D=np.zeros((1, 1)))
        with self.assertRaisesRegex(ValueError, "not well posed"):
            self.spring(D11=np.array([[3.0, 0.0], [0.0, 0.0]]))
        self.spring(D11=np.array([[1.5, 0.0], [0.0, 0.0]]))  # 0.5 * 1.5 < 1: well posed


    def test_arrays_give_the_configs_numbers(self):
        config = dyra.load_config(config_path("lft_spring"))
        ours = dyra.gamma(self.spring(), samples=5000)
        theirs = dyra.gamma(config, samples=5000)
        for key in ("gamma_hat", "worst_index", "peak_frequency", "unstable"):
            self.assertEqual(ours[key], theirs[key], key)
        np.testing.assert_array_equal(ours["worst_delta"], theirs["worst_delta"])
        self.assertEqual(dyra.certify(self.spring())["gamma_upper"], dyra.certify(config)["gamma_upper"])

    def test_closed_form_margin(self):
        # Routh-Hurwitz: unstable exactly where d1 + 2 d2 < -3 (configs/lft_spring.toml).
        model = self.spring(2.2)
        corner = np.diag([-1.1, -1.1])
        inside = np.diag([-0.5, -0.9])
        self.assertFalse(dyra.eval(model, corner)["stable"])
        self.assertTrue(dyra.eval(model, inside)["stable"])
        self.assertEqual(dyra.gamma(self.spring(1.9), samples=20000)["unstable"], 0)

    def test_the_gil_is_released(self):
        # A second Python thread keeps running while gamma computes.
        config = dyra.load_config(config_path("elbow_aid"))
        ticks = []
        done = threading.Event()

        def tick():
            while not done.is_set():
                ticks.append(time.monotonic())
                time.sleep(0.005)

        t = threading.Thread(target=tick)
        t.start()
        start = time.monotonic()
        dyra.gamma(config, samples=30000)
        end = time.monotonic()
        done.set()
        t.join()
        during = [x for x in ticks if start < x < end]
        self.assertGreater(end - start, 0.05)
        self.assertGreater(len(during), 3)

    def test_ctrl_c_stops_a_run(self):
        # 10^8 samples take minutes; a KeyboardInterrupt 0.3 s in stops the run at its next sample.
        config = dyra.load_config(config_path("elbow_aid"))
        timer = threading.Timer(0.3, _thread.interrupt_main)
        start = time.monotonic()
        timer.start()
        with self.assertRaises(KeyboardInterrupt):
            dyra.gamma(config, samples=10**8, threads=1)
        timer.join()
        self.assertLess(time.monotonic() - start, 5.0)
        self.assertEqual(dyra.gamma(config, samples=200)["samples"], 200)  # the module still works


class Errors(unittest.TestCase):
    def test_config_errors_have_the_cli_message(self):
        bad = ["uncertainty.alpha_M=-1"]
        with self.assertRaises(dyra.ConfigError) as caught:
            dyra.load_config(config_path("elbow_aid"), bad)
        cli = subprocess.run([CLI, "gamma", "--config", config_path("elbow_aid"), "--set", bad[0]],
                             capture_output=True, text=True)
        self.assertEqual(cli.returncode, 2)
        self.assertEqual(cli.stderr.strip(), "dyra: error: " + str(caught.exception))
        with self.assertRaises(dyra.ConfigError):
            dyra.load_config("/nonexistent/dyra.toml")

    def test_bad_arrays_are_value_errors(self):
        with self.assertRaisesRegex(ValueError, "plant B11"):
            dyra.Model(A11=np.zeros((2, 2)), B11=np.zeros((3, 2)), B13=np.zeros((2, 1)), C11=np.zeros((2, 2)),
                       C31=np.eye(2), blocks=[("a", 1, 1, 0.1), ("b", 1, 1, 0.1)], K_D=np.zeros((1, 2)))
        with self.assertRaisesRegex(ValueError, "does not stabilize"):
            dyra.Model(A11=np.array([[1.0]]), B11=np.array([[1.0]]), B13=np.array([[1.0]]), C11=np.array([[1.0]]),
                       C31=np.array([[1.0]]), blocks=[("a", 1, 1, 0.1)], K_D=np.array([[0.5]]))
        config = dyra.load_config(config_path("elbow_aid"))
        with self.assertRaisesRegex(ValueError, "Delta: expected"):
            dyra.eval(config, np.zeros((2, 2)))

    def test_sampling_keywords_are_held_to_the_cli_ranges(self):
        # threads=10**6 aborted the interpreter; samples=0 ran the default; 2**41 passed (issue 37 item 6).
        config = dyra.load_config(config_path("elbow_aid"))
        # The ranges are the CLI's own (one option list), named as keywords.
        with self.assertRaisesRegex(ValueError, "threads 1000000: expected 0 to 4096"):
            dyra.gamma(config, samples=100, threads=10**6)
        for samples in (0, 2**41):
            with self.assertRaisesRegex(ValueError, "samples %d: expected 1 to 1099511627776" % samples):
                dyra.gamma(config, samples=samples)
        with self.assertRaisesRegex(TypeError, "gamma.. got an unexpected keyword argument 'sample'; expected one of samples, threads, seed"):
            dyra.gamma(config, sample=100)
        cli = subprocess.run([CLI, "gamma", "--config", config_path("elbow_aid"), "--samples", "0"],
                             capture_output=True, text=True)
        self.assertEqual(cli.returncode, 2)


if __name__ == "__main__":
    unittest.main(verbosity=2)
