"""One point's scenario over the seed 002 base: what a point changes and what it leaves alone."""
import sys
import tempfile
import unittest
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / "deploy" / "sweep_tool"))

from teleop_sweep import spec, variant  # noqa: E402

BASE_PATH = REPO / "deploy" / "scenarios" / "seed002_exp4.yaml"


def point(controller="forward_amortized", delay_s=0.2, jitter_s=0.0, loss=0.0, qos="best_effort",
          time="lockstep", hosts=0):
    return spec.Point(controller, delay_s, jitter_s, "uniform" if jitter_s else "none", loss, qos, time, hosts)


class VariantTest(unittest.TestCase):
    def setUp(self):
        self.base = variant.load_base(BASE_PATH)

    def make(self, p, **kw):
        return variant.make(self.base, BASE_PATH, p, **kw)

    def test_the_command_link_gets_the_points_delay_jitter_and_loss(self):
        s = self.make(point(delay_s=0.3, jitter_s=0.004, loss=0.1), duration_s=4, settle_s=1)
        latency = s["services"]["plant"]["command"]["latency"]
        self.assertEqual(latency, {"delay_s": 0.3, "loss_probability": 0.1, "seed": 1, "preserve_order": True,
                                   "jitter": {"type": "uniform", "s": 0.004}})
        self.assertEqual((s["duration_s"], s["analysis"]["settle_s"]), (4, 1))
        self.assertEqual(s["time"]["mode"], "lockstep")
        self.assertEqual(s["scenario"], point(delay_s=0.3, jitter_s=0.004, loss=0.1).scenario_name)
        self.assertLessEqual(len(s["scenario"]) + 24, 63)  # room for the run id's date and pid
        self.assertEqual(self.base["services"]["plant"]["command"]["latency"]["delay_s"], 0.5)  # base untouched

    def test_pd_g_drops_the_predictor_and_a_mode_sets_it(self):
        s = self.make(point("pd_g"))
        self.assertNotIn("predictor", s["services"]["controller"])
        self.assertEqual(s["services"]["controller"]["control"]["law"], "pd_gravity_tracking")
        s = self.make(point("incremental_trapezoid", delay_s=0.8))
        predictor = s["services"]["controller"]["predictor"]
        self.assertEqual(predictor["mode"], "incremental_trapezoid")
        self.assertEqual(predictor["horizon_s"], 0.8)
        self.assertGreater(predictor["max_horizon_s"], 0.8 + 0.01)  # room for the state age and the plant's period
        self.assertEqual(predictor["horizon_from"]["link"], "slave_command")

    def test_reliable_qos_is_the_control_profile_made_reliable_on_every_control_endpoint(self):
        s = self.make(point(qos="reliable"))
        services = s["services"]
        for name in ("station", "controller", "plant"):
            self.assertEqual(services[name]["publish_qos"], {"profile": "control", "reliability": "reliable"})
        for link in (services["controller"]["reference"], services["controller"]["state"], services["plant"]["command"]):
            self.assertEqual(link["qos"]["reliability"], "reliable")
        self.assertEqual(self.make(point())["services"]["plant"]["command"]["qos"], "control")

    def test_spot_checks_put_the_plant_on_the_second_namespace_host(self):
        s = self.make(point(time="realtime", hosts=2), spot_subnet="10.83.0")
        self.assertEqual(s["hosts"], {"h1": {"address": "10.83.0.1"}, "h2": {"address": "10.83.0.2"}})
        self.assertEqual({n: v["host"] for n, v in s["services"].items()},
                         {"station": "h1", "controller": "h1", "plant": "h2", "delay_estimator": "h1"})
        self.assertEqual(s["time"]["mode"], "realtime")
        self.assertEqual(s["domain_id"], variant.SPOT_DOMAIN_ID)

    def test_a_base_without_an_estimator_on_the_command_link_is_refused_for_the_predictor(self):
        base = variant.load_base(REPO / "deploy" / "scenarios" / "seed002_exp2.yaml")
        self.assertNotIn("predictor", variant.make(base, "exp2.yaml", point("pd_g"))["services"]["controller"])
        with self.assertRaisesRegex(variant.VariantError, "delay_estimator link on services.plant.command"):
            variant.make(base, "exp2.yaml", point("forward_amortized"))

    def test_the_written_file_reads_back_as_the_same_scenario(self):
        s = self.make(point())
        with tempfile.TemporaryDirectory() as tmp:
            text = variant.write(s, Path(tmp) / "p" / "scenario.yaml")
            self.assertEqual(yaml.safe_load(text), s)


if __name__ == "__main__":
    unittest.main()
