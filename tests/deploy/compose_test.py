#!/usr/bin/env python3
"""Tests of deploy/compose (docs/compose.md): the compose set of a scenario over three hosts, checked
through `docker-compose config` (which needs no Docker engine), and the generator's refusals.

    BUILD_DIR=build python3 tests/deploy/compose_test.py -v

Needs build/bin/teleop_launch (or $BUILD_DIR/bin) and Debian's docker-compose (deploy/setup installs
it); without docker-compose the tests that need it fail, they are not skipped.
"""
import filecmp
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
COMPOSE = os.path.join(REPO, "deploy", "compose")
BUILD_DIR = os.environ.get("BUILD_DIR") or os.path.join(REPO, "build")
LAUNCH = os.path.join(BUILD_DIR, "bin", "teleop_launch")
HOSTS = ["h1", "h2", "h3"]
NOT_INSTALLED = ("docker-compose is not installed: install it with deploy/setup (Debian package docker-compose; "
                 "`docker-compose config` needs no Docker engine)")


def placed(seed_file, out_file):
    """`seed_file` placed on three hosts the way tests/integration/hosts_test.cpp does: station on h1,
    controller and delay estimator on h2, plant on h3; h2's clock +50 ms, h3's -50 ms."""
    with open(seed_file, encoding="utf-8") as f:
        s = f.read()
    for svc, host in [("station", "h1"), ("controller", "h2"), ("plant", "h3"), ("delay_estimator", "h2")]:
        key = "\n  " + svc + ":\n"
        at = s.find(key)
        if at >= 0:
            s = s[:at + len(key)] + "    host: " + host + "\n" + s[at + len(key):]
    s += ("\ndomain_id: 177\nhosts:\n  h1: {address: 10.77.0.1}\n  h2: {address: 10.77.0.2, clock_offset_s: 0.05}\n"
          "  h3: {address: 10.77.0.3, clock_offset_s: -0.05}\n")
    with open(out_file, "w", encoding="utf-8") as f:
        f.write(s)
    return out_file


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def generate(scenario, out_dir, *options, env=None):
    e = dict(os.environ, BUILD_DIR=BUILD_DIR)
    e.update(env or {})
    return run([sys.executable, COMPOSE, scenario, out_dir, *options], env=e)


def compose_config(out_dir):
    """The normalised compose file (`docker-compose config`), or a message why there is none."""
    exe = shutil.which("docker-compose")
    if exe is None:
        return None, NOT_INSTALLED
    r = run([exe, "-f", os.path.join(out_dir, "docker-compose.yml"), "config"])
    if r.returncode != 0:
        return None, f"docker-compose config exited {r.returncode}:\n{r.stdout}\n{r.stderr}"
    return yaml.safe_load(r.stdout), None


def setup_packages(array):
    """The packages of deploy/setup's array `array`, read by bash itself (not by the generator's parser)."""
    r = run(["bash", "-c", f'eval "$(sed -n "/^{array}=(/,/)/p" "$1")"; printf "%s\\n" "${{{array}[@]}}"', "bash",
             os.path.join(REPO, "deploy", "setup")])
    assert r.returncode == 0, r.stderr
    return [p for p in r.stdout.split() if p]


ADDRESSES = {"h1": "10.78.0.2", "h2": "10.78.0.3", "h3": "10.78.0.4"}  # the default --subnet 10.78.0
BIN = "/opt/teleop/bin"
LIB = "/opt/teleop/lib"  # the framework's shared libraries, found by the programs as $ORIGIN/../lib


class ThreeHosts(unittest.TestCase):
    """seed002_exp2 over h1 (station, launcher), h2 (controller) and h3 (plant)."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="compose_test-")
        cls.scenario = placed(os.path.join(REPO, "deploy", "scenarios", "seed002_exp2.yaml"),
                              os.path.join(cls.tmp, "seed002_exp2_on_three_hosts.yaml"))
        cls.out = os.path.join(cls.tmp, "out")
        cls.cwd = os.getcwd()
        cls.gen = generate(cls.scenario, cls.out)
        cls.config, cls.config_error = compose_config(cls.out) if cls.gen.returncode == 0 else (None, "not generated")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def setUp(self):
        self.assertEqual(self.gen.returncode, 0, f"deploy/compose failed:\n{self.gen.stdout}\n{self.gen.stderr}")

    def cfg(self):
        if self.config is None:
            self.fail(self.config_error)
        return self.config

    def test_generator_prints_what_it_wrote_and_the_commands(self):
        out = self.gen.stdout
        for f in ["scenario.yaml", "docker-compose.yml", "Dockerfile"] + [f"cyclonedds/{h}.xml" for h in HOSTS]:
            self.assertIn(os.path.join("out", f), out)
            self.assertTrue(os.path.isfile(os.path.join(self.out, f)), f)
        compose_file = os.path.realpath(os.path.join(self.out, "docker-compose.yml"))
        up = re.findall(r"docker-compose -f (\S+) up --exit-code-from h1$", out, re.M)
        self.assertEqual(len(up), 1, out)
        self.assertEqual(os.path.realpath(os.path.join(self.cwd, up[0])), compose_file)
        build = re.findall(r"DOCKER_BUILDKIT=1 docker build --network host -t teleop:latest -f (\S+) (\S+)$", out, re.M)
        self.assertEqual(len(build), 1, out)
        self.assertEqual(os.path.realpath(os.path.join(self.cwd, build[0][0])),
                         os.path.realpath(os.path.join(self.out, "Dockerfile")))
        self.assertEqual(os.path.realpath(os.path.join(self.cwd, build[0][1])), os.path.realpath(REPO))

    def test_config_is_valid_with_one_service_per_host_and_nothing_else(self):
        services = self.cfg()["services"]
        self.assertEqual(sorted(services), HOSTS)
        for host, svc in services.items():
            self.assertEqual(svc.get("hostname"), host)

    def test_every_service_is_on_the_teleop_bridge_network_at_its_fixed_address(self):
        cfg = self.cfg()
        self.assertEqual(list(cfg["networks"]), ["teleop"])
        self.assertEqual(cfg["networks"]["teleop"].get("driver", "bridge"), "bridge")
        self.assertEqual(cfg["networks"]["teleop"]["ipam"]["config"], [{"subnet": "10.78.0.0/24"}])
        for host, svc in cfg["services"].items():
            self.assertEqual(svc["networks"], {"teleop": {"ipv4_address": ADDRESSES[host]}}, host)

    def test_volumes_mount_the_set_read_only_and_the_runs_read_write(self):
        for host, svc in self.cfg()["services"].items():
            mounts = {}
            for v in svc["volumes"]:
                parts = v.split(":") if isinstance(v, str) else [v["source"], v["target"], "ro" if v.get("read_only") else "rw"]
                mounts[parts[1]] = (parts[0], parts[2] if len(parts) > 2 else "rw")
            self.assertEqual(sorted(mounts), ["/runs", "/teleop"], host)
            self.assertEqual(mounts["/teleop"], (self.out, "ro"), host)
            self.assertEqual(mounts["/runs"], (os.path.join(self.out, "runs"), "rw"), host)
        self.assertTrue(os.path.isdir(os.path.join(self.out, "runs")))

    def test_the_image_is_built_once_from_the_repository(self):
        services = self.cfg()["services"]
        built = [h for h, s in services.items() if "build" in s]
        self.assertEqual(len(built), 1, built)
        build = services[built[0]]["build"]
        self.assertEqual(os.path.realpath(build["context"]), os.path.realpath(REPO))
        self.assertEqual(build["network"], "host")  # the build's apt-get
        dockerfile = os.path.join(build["context"], build["dockerfile"])
        self.assertEqual(os.path.realpath(dockerfile), os.path.realpath(os.path.join(self.out, "Dockerfile")))
        self.assertEqual(len({s["image"] for s in services.values()}), 1)
        # The one that builds is created first: not the launcher, which depends on the agents.
        self.assertNotEqual(built[0], "h1")

    def test_each_service_has_its_own_cyclone_config_naming_every_other_host(self):
        for host, svc in self.cfg()["services"].items():
            env = svc["environment"]
            env = dict(e.split("=", 1) for e in env) if isinstance(env, list) else env
            self.assertEqual(env["CYCLONEDDS_URI"], f"file:///teleop/cyclonedds/{host}.xml")
            xml = os.path.join(self.out, "cyclonedds", f"{host}.xml")
            self.assertTrue(os.path.isfile(xml), xml)
            peers = {p.get("address") for p in ET.parse(xml).getroot().iter("{https://cdds.io/config}Peer")}
            for other in HOSTS:
                if other != host:
                    self.assertIn(ADDRESSES[other], peers, f"{xml} does not name {other}'s address as a Peer")
            self.assertFalse(any(p.startswith("10.77.") for p in peers), peers)

    def test_command_lines(self):
        services = self.cfg()["services"]
        for host in ["h2", "h3"]:
            self.assertEqual(services[host]["command"],
                             [BIN + "/teleop_agent", "--host", host, "--scenario", "/teleop/scenario.yaml",
                              "--work-dir", f"/runs/agent-{host}"])
            self.assertEqual(str(services[host].get("restart", "no")), "no")
        launcher = services["h1"]
        cmd = launcher["command"]
        self.assertEqual(cmd[0], BIN + "/teleop_launch")
        self.assertNotIn("--security", cmd)
        self.assertEqual(cmd[1], "/teleop/scenario.yaml")
        self.assertEqual(cmd[cmd.index("--host") + 1], "h1")
        self.assertEqual(cmd[cmd.index("--runs-root") + 1], "/runs")
        self.assertIn("--no-progress", cmd)
        self.assertEqual(sorted(launcher["depends_on"]), ["h2", "h3"])

    def test_generated_scenario_loads_and_reaches_the_hosts_at_their_container_addresses(self):
        generated = os.path.join(self.out, "scenario.yaml")
        r = run([LAUNCH, "--check", generated])
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("scenario OK", r.stdout)
        with open(generated, encoding="utf-8") as f:
            new = yaml.safe_load(f)
        with open(self.scenario, encoding="utf-8") as f:
            old = yaml.safe_load(f)
        self.assertEqual({h: v["address"] for h, v in new["hosts"].items()}, ADDRESSES)
        self.assertEqual(new["hosts"]["h2"]["clock_offset_s"], 0.05)
        self.assertEqual(new["hosts"]["h3"]["clock_offset_s"], -0.05)
        for h in HOSTS:
            old["hosts"][h]["address"] = ADDRESSES[h]
        self.assertEqual(new, old, "the generated scenario differs from the original beyond the addresses")

    def test_dockerfile_builds_in_one_stage_and_runs_in_another_with_only_the_runtime_packages(self):
        with open(os.path.join(self.out, "Dockerfile"), encoding="utf-8") as f:
            text = f.read()
        lines = text.splitlines()
        self.assertEqual([l for l in lines if l.startswith("FROM ")], ["FROM debian:12 AS build", "FROM debian:12 AS runtime"])
        runtime_at = lines.index("FROM debian:12 AS runtime")
        install = [(i, l.replace("&&", " ").split()) for i, l in enumerate(lines) if "apt-get install" in l]
        self.assertEqual(len(install), 2, install)
        (b_at, b_words), (r_at, r_words) = install
        self.assertLess(b_at, runtime_at)
        self.assertGreater(r_at, runtime_at)
        build, runtime = setup_packages("build_packages"), setup_packages("runtime_packages")
        self.assertGreater(len(build), 8)
        self.assertEqual([p for p in build if p not in b_words], [], "build packages missing from the build stage")
        self.assertEqual(sorted(w for w in r_words[r_words.index("--no-install-recommends") + 1:]
                                if not w.startswith("rm") and w not in ("-rf", "/var/lib/apt/lists/*")),
                         sorted(runtime))
        for tool in ["g++", "cmake", "clang-14", "libgtest-dev", "python3-matplotlib"]:
            self.assertNotIn(tool, r_words)
        self.assertIn("cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTELEOP_BUILD_TESTS=OFF -DTELEOP_BUILD_BENCHMARKS=OFF",
                      text)
        self.assertIn("--mount=type=cache,target=/ccache", text)
        for target in ["teleop_launch", "teleop_agent", "teleop_station", "teleop_plant", "teleop_controller",
                       "teleop_delay_estimator"]:
            self.assertIn("--target " + target, text)
        self.assertIn(f"COPY --from=build /out/bin/ {BIN}/", lines[runtime_at:])
        self.assertIn(f"COPY --from=build /out/lib/ {LIB}/", lines[runtime_at:])
        copies = [l.split()[1] for l in lines[:runtime_at] if l.startswith("COPY ")]
        for needed in ["CMakeLists.txt", "cmake", "common", "idl", "services", "tools", "deploy"]:
            self.assertIn(needed, copies)
        self.assertFalse([c for c in copies if c.startswith("build") or c.startswith(".git")], copies)


class ShippedThreeHosts(unittest.TestCase):
    """deploy/scenarios/seed002_exp2_three_hosts.yaml is seed002_exp2.yaml placed on three hosts, nothing else."""

    def test_it_is_seed002_exp2_but_for_the_placement(self):
        def load(name):
            with open(os.path.join(REPO, "deploy", "scenarios", name), encoding="utf-8") as f:
                return yaml.safe_load(f)
        three, one = load("seed002_exp2_three_hosts.yaml"), load("seed002_exp2.yaml")
        self.assertEqual(sorted(three["hosts"]), HOSTS)
        self.assertEqual({s: v.pop("host") for s, v in three["services"].items()},
                         {"station": "h1", "controller": "h2", "plant": "h3"})
        for key in ["hosts", "domain_id", "scenario"]:
            three.pop(key)
        one.pop("scenario")
        self.assertEqual(three, one)


class Options(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="compose_test-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_scenario_without_hosts_exits_2_naming_the_file(self):
        seed = os.path.join(REPO, "deploy", "scenarios", "seed002_exp2.yaml")
        r = generate(seed, os.path.join(self.tmp, "out"))
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn(seed, r.stderr)
        self.assertIn("hosts", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "out", "docker-compose.yml")))

    def test_launcher_host_option(self):
        scenario = placed(os.path.join(REPO, "deploy", "scenarios", "seed002_exp2.yaml"),
                          os.path.join(self.tmp, "three.yaml"))
        out = os.path.join(self.tmp, "out")
        r = generate(scenario, out, "--launcher-host", "h2", "--image", "teleop-test:1")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("up --exit-code-from h2", r.stdout)
        cfg, error = compose_config(out)
        if cfg is None:
            self.fail(error)
        services = cfg["services"]
        self.assertEqual(services["h2"]["command"][0], BIN + "/teleop_launch")
        self.assertEqual(sorted(services["h2"]["depends_on"]), ["h1", "h3"])
        for h in ["h1", "h3"]:
            self.assertEqual(services[h]["command"][:3], [BIN + "/teleop_agent", "--host", h])
        self.assertEqual({s["image"] for s in services.values()}, {"teleop-test:1"})

        r = generate(scenario, out, "--launcher-host", "h9")
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn("h9", r.stderr)

    def test_reference_files_are_copied_alongside(self):
        example = os.path.join(REPO, "deploy", "scenarios", "examples")
        src = os.path.join(self.tmp, "src")
        os.makedirs(src)
        scenario = placed(os.path.join(example, "csv_replay_figure_eight.yaml"), os.path.join(src, "csv.yaml"))
        shutil.copyfile(os.path.join(example, "figure_eight.csv"), os.path.join(src, "figure_eight.csv"))
        out = os.path.join(self.tmp, "out")
        r = generate(scenario, out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertTrue(filecmp.cmp(os.path.join(src, "figure_eight.csv"), os.path.join(out, "figure_eight.csv"),
                                    shallow=False))
        r = run([LAUNCH, "--check", os.path.join(out, "scenario.yaml")])
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

    def test_from_build_copies_the_built_binaries_without_debug_sections_into_a_runtime_only_image(self):
        scenario = placed(os.path.join(REPO, "deploy", "scenarios", "seed002_exp2.yaml"),
                          os.path.join(self.tmp, "three.yaml"))
        out = os.path.join(self.tmp, "out")
        r = generate(scenario, out, "--from-build", "--subnet", "10.79.3")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        with open(os.path.join(out, "Dockerfile"), encoding="utf-8") as f:
            lines = f.read().splitlines()
        self.assertEqual([l for l in lines if l.startswith("FROM ")], ["FROM debian:12 AS runtime"])
        self.assertIn(f"COPY bin/ {BIN}/", lines)
        self.assertIn(f"COPY lib/ {LIB}/", lines)
        for library in ["libteleop_config.so", "libteleop_laws.so", "libteleop_dds.so", "libteleop_plugin.so"]:
            copied = os.path.join(out, "lib", library)
            self.assertTrue(os.path.isfile(copied), copied)
            self.assertLess(os.path.getsize(copied), os.path.getsize(os.path.join(BUILD_DIR, "lib", library)), library)
        for t in ["teleop_launch", "teleop_agent", "teleop_station", "teleop_plant", "teleop_controller",
                  "teleop_delay_estimator"]:
            copied = os.path.join(out, "bin", t)
            self.assertTrue(os.access(copied, os.X_OK), copied)
            self.assertLess(os.path.getsize(copied), os.path.getsize(os.path.join(BUILD_DIR, "bin", t)), t)
        cfg, error = compose_config(out)
        if cfg is None:
            self.fail(error)
        build = [s["build"] for s in cfg["services"].values() if "build" in s]
        self.assertEqual([os.path.realpath(b["context"]) for b in build], [os.path.realpath(out)])
        self.assertEqual(cfg["services"]["h3"]["networks"], {"teleop": {"ipv4_address": "10.79.3.4"}})

    def test_security_copies_the_credentials_and_runs_every_process_with_them(self):
        scenario = placed(os.path.join(REPO, "deploy", "scenarios", "seed002_exp2.yaml"),
                          os.path.join(self.tmp, "three.yaml"))
        creds = os.path.join(self.tmp, "creds")
        r = run([os.path.join(REPO, "deploy", "security", "make-credentials"), scenario, creds],
                env=dict(os.environ, BUILD_DIR=BUILD_DIR))
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        out = os.path.join(self.tmp, "out")
        r = generate(scenario, out, "--security", creds)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertTrue(filecmp.cmp(os.path.join(creds, "governance.p7s"), os.path.join(out, "security", "governance.p7s"),
                                    shallow=False))
        self.assertFalse(os.path.exists(os.path.join(out, "security", "ca", "ca.key")))
        with open(os.path.join(out, "security", "plant.security.xml"), encoding="utf-8") as f:
            fragment = f.read()
        self.assertIn("file:///teleop/security/plant/key.pem", fragment)
        self.assertNotIn(creds, fragment)
        cfg, error = compose_config(out)
        if cfg is None:
            self.fail(error)
        for host, svc in cfg["services"].items():
            cmd = svc["command"]
            self.assertEqual(cmd[cmd.index("--security") + 1], "/teleop/security", host)

        r = generate(scenario, os.path.join(self.tmp, "out2"), "--security", self.tmp)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn("credentials", r.stderr)

    def test_bad_subnet_exits_2_naming_the_option(self):
        scenario = placed(os.path.join(REPO, "deploy", "scenarios", "seed002_exp2.yaml"),
                          os.path.join(self.tmp, "three.yaml"))
        for bad in ["10.78", "10.78.0.1", "10.300.0", "a.b.c"]:
            r = generate(scenario, os.path.join(self.tmp, "out"), "--subnet", bad)
            self.assertEqual(r.returncode, 2, bad + ": " + r.stdout + r.stderr)
            self.assertIn("--subnet", r.stderr)
            self.assertIn(bad, r.stderr)

    def test_missing_launcher_binary_says_to_run_setup(self):
        scenario = placed(os.path.join(REPO, "deploy", "scenarios", "seed002_exp2.yaml"),
                          os.path.join(self.tmp, "three.yaml"))
        r = generate(scenario, os.path.join(self.tmp, "out"), env={"BUILD_DIR": os.path.join(self.tmp, "nobuild")})
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("deploy/setup", r.stderr)
        self.assertIn("teleop_launch", r.stderr)


if __name__ == "__main__":
    if not os.access(LAUNCH, os.X_OK):
        sys.exit(f"compose_test: {LAUNCH} is not built: run deploy/setup (or set BUILD_DIR)")
    unittest.main()
