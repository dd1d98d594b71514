#!/usr/bin/env python3
"""The installed package (docs/building.md, "Installed package"): this build installed to a temporary
prefix with `cmake --install`, a project outside the tree (consumer/) built against it with
find_package(teleop) and nothing else, and the installed launcher run.

    BUILD_DIR=build TELEOP_VERSION=0.1.0 python3 tests/install/install_test.py -v

Needs a complete build (CTest builds nothing: `cmake --install` copies what the build made; it
fails naming the file a missing target would have made). Prints each step's time.
"""
import filecmp
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
BUILD_DIR = os.path.abspath(os.environ.get("BUILD_DIR") or os.path.join(REPO, "build"))
VERSION = os.environ.get("TELEOP_VERSION", "")
SCENARIO = os.path.join(REPO, "deploy", "scenarios", "seed002_exp2.yaml")
# What issue 23 asks of the package; the rest of the installed set is derived by the build.
REQUIRED_TARGETS = ["core", "robots", "dds", "config", "control", "laws", "inputs", "plugin", "runtime", "runfolder",
                    "analysis", "process", "idl"]
REQUIRED_PROGRAMS = ["teleop_launch", "teleop_agent", "teleop_station", "teleop_plant", "teleop_controller",
                     "teleop_delay_estimator", "teleop_linearize", "teleop_runfolder_schema"]


def run(cmd, env=None, cwd=None):
    started = time.monotonic()
    result = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd)
    print(f"  {time.monotonic() - started:6.2f} s  {' '.join(os.path.basename(c) if i == 0 else c for i, c in enumerate(cmd))}",
          file=sys.stderr)
    return result


def launcher_env():
    """The environment without a Cyclone configuration of the caller's: the launcher must find its own."""
    env = dict(os.environ)
    env.pop("CYCLONEDDS_URI", None)
    env.pop("TELEOP_CYCLONEDDS_CONFIG", None)
    return env


def install_to_temporary_prefix(folder=None):
    """(folder, prefix in it) with this build installed to the prefix (a copy: fast); `folder` is
    emptied first, a new temporary folder by default."""
    if folder is None:
        tmp = tempfile.mkdtemp(prefix="teleop-install-")
    else:
        shutil.rmtree(folder, ignore_errors=True)
        os.makedirs(folder)
        tmp = folder
    prefix = os.path.join(tmp, "prefix")
    installed = run(["cmake", "--install", BUILD_DIR, "--prefix", prefix])
    if installed.returncode != 0:
        raise RuntimeError("cmake --install failed:\n" + installed.stdout + installed.stderr)
    return tmp, prefix


def major_minor(version):
    return ".".join(version.split(".")[:2])


def computed_figures(summary):
    """summary.json's figures that lockstep fixes (tracking), without what the host's clock measured."""
    return summary["tracking"]


class InstalledPackage(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not re.fullmatch(r"\d+\.\d+\.\d+", VERSION):
            raise RuntimeError(f"TELEOP_VERSION must be the project's version X.Y.Z (got '{VERSION}')")
        cls.tmp, cls.prefix = install_to_temporary_prefix()
        # The consumer's sources copied out of the tree: nothing in its build can name a path in it.
        cls.consumer_src = os.path.join(cls.tmp, "consumer")
        shutil.copytree(os.path.join(HERE, "consumer"), cls.consumer_src)
        cls.configured = cls.configure_consumer(major_minor(VERSION), "build")
        if cls.configured.returncode != 0:
            raise RuntimeError("the consumer's configure failed:\n" + cls.configured.stdout + cls.configured.stderr)
        built = run(["cmake", "--build", os.path.join(cls.tmp, "build")])
        if built.returncode != 0:
            raise RuntimeError("the consumer's build failed:\n" + built.stdout + built.stderr)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    @classmethod
    def configure_consumer(cls, wanted_version, build_name):
        generator = ["-G", "Ninja"] if shutil.which("ninja") else []
        return run(["cmake", "-S", cls.consumer_src, "-B", os.path.join(cls.tmp, build_name), *generator,
                    f"-DCMAKE_PREFIX_PATH={cls.prefix}", f"-DTELEOP_VERSION_WANTED={wanted_version}",
                    "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF"])

    def test_layout(self):
        p = self.prefix
        for header in ["robots/robot_model.hpp", "control/control_law.hpp", "control/task_to_joint.hpp",
                       "config/scenario.hpp", "dds/participant.hpp", "runtime/service_main.hpp", "teleop.h"]:
            self.assertTrue(os.path.isfile(os.path.join(p, "include", "teleop", header)), header)
        for program in REQUIRED_PROGRAMS:
            self.assertTrue(os.access(os.path.join(p, "bin", program), os.X_OK), program)
        self.assertTrue(filecmp.cmp(os.path.join(REPO, "idl", "teleop.idl"),
                                    os.path.join(p, "share", "teleop", "idl", "teleop.idl"), shallow=False))
        cmake_dir = os.path.join(p, "lib", "cmake", "teleop")
        for name in ["teleopConfig.cmake", "teleopConfigVersion.cmake", "teleopTargets.cmake"]:
            self.assertTrue(os.path.isfile(os.path.join(cmake_dir, name)), name)
        # Relocatable: no installed CMake file names the source or the build tree.
        for f in glob.glob(os.path.join(cmake_dir, "*.cmake")):
            with open(f, encoding="utf-8") as text:
                content = text.read()
            self.assertNotIn(REPO, content, f)
            self.assertNotIn(BUILD_DIR, content, f)

    def test_every_exported_library_is_installed(self):
        cmake_dir = os.path.join(self.prefix, "lib", "cmake", "teleop")
        with open(os.path.join(cmake_dir, "teleopTargets.cmake"), encoding="utf-8") as f:
            targets = re.findall(r"add_library\(teleop::(\w+) (\w+) IMPORTED\)", f.read())
        names = [name for name, _ in targets]
        for name in REQUIRED_TARGETS:
            self.assertIn(name, names)
        locations = []
        for f in glob.glob(os.path.join(cmake_dir, "teleopTargets-*.cmake")):
            with open(f, encoding="utf-8") as text:
                locations += re.findall(r'IMPORTED_LOCATION_\w+ "\$\{_IMPORT_PREFIX\}/([^"]+)"', text.read())
        built = [name for name, kind in targets if kind in ("STATIC", "SHARED")]
        self.assertEqual(len(locations), len(built), (locations, built))
        # Shared (TELEOP_SHARED_LIBS, the default): a plugin and the services share each registry.
        self.assertEqual({kind for _, kind in targets if kind != "INTERFACE"}, {"SHARED"}, targets)
        for location in locations:
            self.assertTrue(os.path.isfile(os.path.join(self.prefix, location)), location)

    def test_consumer_prints_what_the_tree_computes(self):
        self.assertIn(f"teleop {VERSION} from {os.path.join(self.prefix, 'lib', 'cmake', 'teleop')}",
                      self.configured.stdout)
        installed = run([os.path.join(self.tmp, "build", "omni_gravity")])
        in_tree = run([os.path.join(BUILD_DIR, "bin", "omni_gravity_in_tree")])
        self.assertEqual(installed.returncode, 0, installed.stderr)
        self.assertEqual(in_tree.returncode, 0, in_tree.stderr)
        self.assertEqual(installed.stdout, in_tree.stdout)
        lines = dict(line.split(" ", 1) for line in installed.stdout.splitlines())
        self.assertEqual(lines["teleop"], VERSION)  # teleop_version.hpp
        self.assertEqual(lines["model"], "phantom_omni dof 3")
        gravity = [float(v) for v in lines["gravity_Nm"].split()]
        self.assertEqual(len(gravity), 3)
        self.assertEqual(gravity[0], 0.0)  # the base joint's axis is vertical
        self.assertNotEqual(gravity[1], 0.0)
        recovered = [float(v) for v in lines["ik_q_rad"].split()]
        for got, want in zip(recovered, [0.1, 0.3, -0.2]):
            self.assertAlmostEqual(got, want, places=9)

    def test_an_incompatible_version_is_refused(self):
        major, minor = (int(v) for v in VERSION.split(".")[:2])
        # 99.0: a newer major; the next minor: before 1.0 the C++ API may change (SameMinorVersion).
        for wanted in ["99.0", f"{major}.{minor + 1}"]:
            refused = self.configure_consumer(wanted, "build-" + wanted)
            self.assertNotEqual(refused.returncode, 0, wanted)
            self.assertIn(f'compatible with requested version "{wanted}"', " ".join(refused.stderr.split()))

    def test_installed_launcher_checks_a_shipped_scenario(self):
        checked = run([os.path.join(self.prefix, "bin", "teleop_launch"), "--check", SCENARIO], env=launcher_env())
        self.assertEqual(checked.returncode, 0, checked.stdout + checked.stderr)

    def test_installed_lockstep_run_computes_what_the_tree_does(self):
        runs = {}
        for name, bin_dir in [("installed", os.path.join(self.prefix, "bin")), ("tree", os.path.join(BUILD_DIR, "bin"))]:
            run_dir = os.path.join(self.tmp, "run-" + name)
            launched = run([os.path.join(bin_dir, "teleop_launch"), SCENARIO, "--run-dir", run_dir, "--no-progress"],
                           env=launcher_env(), cwd=self.tmp)
            self.assertEqual(launched.returncode, 0, launched.stdout + launched.stderr)
            with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
                runs[name] = (launched, json.load(f))
        launched, summary = runs["installed"]
        self.assertEqual(summary["run"]["status"], "completed")
        # The installed tree's own Cyclone configuration, not the repository's.
        loopback = os.path.join(self.prefix, "share", "teleop", "cyclonedds", "loopback.xml")
        self.assertIn("CYCLONEDDS_URI file://" + loopback, launched.stdout + launched.stderr)
        self.assertEqual(computed_figures(summary), computed_figures(runs["tree"][1]))


class LabPlugin(unittest.TestCase):
    """examples/lab_plugin, a lab's own robot, device and control law in a plugin: copied out of the
    tree, built against the installed prefix (find_package), its own tests run, and its scenario run by
    the installed launcher and services, which load the plugin the scenario names."""

    @classmethod
    def setUpClass(cls):
        # A fixed folder of the build: the same paths relative to it in every clone, so that ccache
        # (its base dir, below) finds the example's objects compiled before (a cold build takes 40 s here).
        cls.tmp, cls.prefix = install_to_temporary_prefix(os.path.join(BUILD_DIR, "tests", "install", "lab_plugin_work"))
        cls.src = os.path.join(cls.tmp, "lab_plugin")
        shutil.copytree(os.path.join(REPO, "examples", "lab_plugin"), cls.src)
        cls.build = os.path.join(cls.tmp, "lab_build")
        generator = ["-G", "Ninja"] if shutil.which("ninja") else []
        # ccache with the work folder as its base dir and no hash of the compile's folder, as the
        # framework's own build does (cmake/build_speed.cmake): a clone at another path hits too.
        launcher = ([f"-DCMAKE_CXX_COMPILER_LAUNCHER=cmake;-E;env;CCACHE_BASEDIR={cls.tmp};CCACHE_NOHASHDIR=1;"
                     f"{shutil.which('ccache')}"] if shutil.which("ccache") else [])
        configured = run(["cmake", "-S", cls.src, "-B", cls.build, *generator, *launcher,
                          f"-DCMAKE_PREFIX_PATH={cls.prefix}", "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF"])
        if configured.returncode != 0:
            raise RuntimeError("the lab plugin's configure failed:\n" + configured.stdout + configured.stderr)
        built = run(["cmake", "--build", cls.build])
        if built.returncode != 0:
            raise RuntimeError("the lab plugin's build failed:\n" + built.stdout + built.stderr)
        cls.launch = os.path.join(cls.prefix, "bin", "teleop_launch")
        cls.plugin = os.path.join(cls.build, "liblab_plugin.so")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_its_own_tests_pass(self):
        tested = run(["ctest", "--test-dir", self.build, "--output-on-failure"])
        self.assertEqual(tested.returncode, 0, tested.stdout + tested.stderr)
        self.assertRegex(tested.stdout, r"100% tests passed, 0 tests failed out of [1-9]\d*")

    def test_its_scenario_runs_through_the_stock_services_and_settles(self):
        run_dir = os.path.join(self.tmp, "lab_run")
        launched = run([self.launch, os.path.join(self.build, "lab_arm.yaml"), "--run-dir", run_dir, "--no-progress"],
                       env=launcher_env(), cwd=self.tmp)
        self.assertEqual(launched.returncode, 0, launched.stdout + launched.stderr)
        print(launched.stdout, file=sys.stderr)
        with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
            summary = json.load(f)
        self.assertEqual(summary["run"]["status"], "completed")
        step = summary["step_response"]["arm"]
        self.assertEqual(step["outcome"], "settled")
        self.assertEqual(step["design"]["law"], "filtered_pd")  # the plugin's law, reporting its design
        for settling in step["settling_time_s"]:
            self.assertLess(settling, 0.5)  # [s]: the example's gains aim at about 0.25 s
        self.assertLess(summary["tracking"]["arm"]["rms_mm"], 1.0)
        with open(os.path.join(run_dir, "controller.csv"), encoding="utf-8") as f:
            header = f.readline().strip().split(",")
        self.assertEqual(header[-2:], ["dq_filtered0", "dq_filtered1"])  # the law's own columns

    def test_the_schema_holds_its_components_and_a_bad_plugin_is_refused(self):
        schema = run([self.launch, "--plugin", self.plugin, "--schema"], env=launcher_env())
        self.assertEqual(schema.returncode, 0, schema.stderr)
        for key in ['"velocity_cutoff_hz"', '"filtered_pd"', '"planar_arm"']:
            self.assertIn(key, schema.stdout)
        plain = run([self.launch, "--schema"], env=launcher_env())
        self.assertNotIn('"filtered_pd"', plain.stdout)
        with open(os.path.join(self.build, "lab_arm.yaml"), encoding="utf-8") as f:
            text = f.read()
        broken = os.path.join(self.build, "lab_arm_missing_plugin.yaml")
        with open(broken, "w", encoding="utf-8") as f:
            f.write(text.replace("plugins: [liblab_plugin.so]", "plugins: [liblab_missing.so]"))
        refused = run([self.launch, "--check", broken], env=launcher_env())
        self.assertEqual(refused.returncode, 2, refused.stdout + refused.stderr)
        self.assertIn(broken + ": plugins[0]: " + os.path.join(self.build, "liblab_missing.so") +
                      ": plugin file does not exist", refused.stderr)


if __name__ == "__main__":
    unittest.main()
