"""The YAML run configuration: the shipped paper defaults, and bad files named precisely."""
import pathlib

import numpy as np
import pytest

from quadctl import _core as c


@pytest.fixture(scope="module")
def config_path(repo):
    return repo / "models" / "go1" / "quadctl.yaml"


def test_shipped_config_has_the_paper_values(config_path):
    cfg = c.load_config(str(config_path))
    np.testing.assert_array_equal(cfg.impedance.K, 1000 * np.eye(3))  # K_xd = 1000 I
    np.testing.assert_array_equal(cfg.impedance.B, 44 * np.eye(3))  # B_xd = 44 I
    assert cfg.impedance.mode == c.ImpedanceMode.JOINT_PD
    assert cfg.impedance.joint_coupling_feed_forward is False  # Eq. 50 diagonals only (paper)
    # ours, on by measurement (docs/paper-notes.md item 28); false/false is the paper
    assert cfg.stance_force_feed_forward is True and cfg.stance_force_ramp == 0.05
    assert cfg.gait.support_stroke_matches_speed is True
    g = cfg.body_controller
    assert (g.k_x, g.k_y, g.k_theta) == (0.55, 0.55, 3.5)
    b = cfg.section("body_controller")  # ours: Eq. P1, the path's time scaled into the step envelope
    assert (b["path_time_scaling"], b["path_envelope_share"]) == (True, 0.9)
    assert cfg.gait.occupancy == 0.8 and cfg.gait.curve_support_share == 0.6
    assert cfg.gait.base_height == 0.3
    lim = cfg.gait.step_limits
    assert (lim.max_length, lim.min_frequency, lim.max_frequency) == (0.18, 1.0, 2.0)
    assert pathlib.Path(cfg.urdf_path).is_file() and pathlib.Path(cfg.mjcf_path).is_file()
    model = c.load_model_from_config(cfg)
    assert model.legs[0].armature == cfg.rotor_armature


def test_full_gain_matrix(config_path):
    text = config_path.read_text().replace(
        "stiffness: [1000, 1000, 1000]", "stiffness: [[1000, 10, 0], [10, 900, 0], [0, 0, 800]]")
    cfg = c.load_config_from_string(text, str(config_path.parent))
    np.testing.assert_array_equal(cfg.impedance.K, [[1000, 10, 0], [10, 900, 0], [0, 0, 800]])


def test_joint_coupling_option_is_read(config_path):
    text = config_path.read_text().replace("joint_coupling_feed_forward: false", "joint_coupling_feed_forward: true")
    assert c.load_config_from_string(text, str(config_path.parent)).impedance.joint_coupling_feed_forward is True


def test_stance_force_and_stroke_options_are_read(config_path):
    text = (config_path.read_text()
            .replace("stance_force_feed_forward: true", "stance_force_feed_forward: false")
            .replace("stance_force_ramp: 0.05", "stance_force_ramp: 0.1")
            .replace("support_stroke_matches_speed: true", "support_stroke_matches_speed: false"))
    cfg = c.load_config_from_string(text, str(config_path.parent))
    assert cfg.stance_force_feed_forward is False and cfg.stance_force_ramp == 0.1
    assert cfg.gait.support_stroke_matches_speed is False
    cfg = c.load_config(str(config_path), ["impedance.stance_force_feed_forward=false",
                                           "gait.support_stroke_matches_speed=false"])
    assert cfg.stance_force_feed_forward is False and cfg.gait.support_stroke_matches_speed is False


@pytest.mark.parametrize("old,new,message", [
    ("  k_theta: 3.5", "  k_theta: 3.5\n  k_thetta: 1", "body_controller.k_thetta: unknown key"),
    ("  k_theta: 3.5\n", "", "body_controller.k_theta: missing key"),
    ("occupancy: 0.8", "occupancy: 1.2", "gait.occupancy: value 1.2 is out of range (0, 1)"),
    ("occupancy: 0.8", "occupancy: fast", "gait.occupancy: expected a number, got 'fast'"),
    ("occupancy: 0.8", "occupancy: .nan", "gait.occupancy: value nan is out of range (0, 1)"),
    ("type: trot", "type: gallop", "gait.type: unknown gait 'gallop'"),
    ("mode: joint_pd", "mode: torque", "impedance.mode: unknown impedance mode 'torque'"),
    ("damping: [44, 44, 44]", "damping: [44, 44]", "impedance.damping: expected 3 numbers"),
    ("damping: [44, 44, 44]", "damping: [44, -1, 44]", "impedance.damping[1][1]: value -1 is out of range [0, 1000]"),
    # issue 13 item 10: one range per quantity, the LCM parameter command's
    ("stiffness: [1000, 1000, 1000]", "stiffness: [1000, 0, 1000]",
     "impedance.stiffness[1][1]: value 0 is out of range (0, 10000]"),
    ("stiffness: [1000, 1000, 1000]", "stiffness: [1000, 1e7, 1000]",
     "impedance.stiffness[1][1]: value 1e+07 is out of range (0, 10000]"),
    ("damping: [44, 44, 44]", "damping: [44, 1001, 44]",
     "impedance.damping[1][1]: value 1001 is out of range [0, 1000]"),
    ("stiffness: [1000, 1000, 1000]", "stiffness: [[1, 2, 0], [0, 1, 0], [0, 0, 1]]", "must be symmetric"),
    ("feed_forward: true", "feed_forward: 3", "impedance.feed_forward: expected true or false"),
    ("joint_coupling_feed_forward: false", "joint_coupling_feed_forward: maybe",
     "impedance.joint_coupling_feed_forward: expected true or false"),
    ("  joint_coupling_feed_forward: false\n", "", "impedance.joint_coupling_feed_forward: missing key"),
    ("  stance_force_feed_forward: true\n", "", "impedance.stance_force_feed_forward: missing key"),
    ("stance_force_feed_forward: true", "stance_force_feed_forward: 1",
     "impedance.stance_force_feed_forward: expected true or false"),
    ("  stance_force_ramp: 0.05", "", "impedance.stance_force_ramp: missing key"),
    ("stance_force_ramp: 0.05", "stance_force_ramp: 0", "impedance.stance_force_ramp: value 0 is out of range"),
    ("  support_stroke_matches_speed: true\n", "", "gait.support_stroke_matches_speed: missing key"),
    ("urdf: go1.urdf", "urdf: nowhere.urdf", "model.urdf: model file"),
    ("max_frequency: 2.0", "max_frequency: 0.5", "gait.max_frequency: must be >= gait.min_frequency"),
    ("rotor_armature: [0.00403, 0.00403, 0.00906]", "rotor_armature: 0.004",
     "model.rotor_armature: expected a list of 3"),
    ("impedance:", "impedancee:", "impedancee: unknown key"),
    ("model:", "model: [", "not valid YAML"),
    ("  k_x: 0.55", "  k_x: 0.55\n  k_x: 50", "body_controller.k_x: appears twice"),
    ("occupancy: 0.8", "occupancy: '0.8'", "gait.occupancy: expected a number, got the quoted string '0.8'"),
    ("lying_joint_angles: [0.0, 1.14, -2.70]", "lying_joint_angles: [0.0, 1.14, -3.0]", "beyond its limits"),
    ("  step_height: 0.06", "  step_height: 0.25", "takes a foot out of reach"),
    # the simulated sensors (docs/model-choices.md §5)
    ("  model: ideal", "  model: perfect", "sensors.model: unknown sensor model 'perfect' (expected ideal or go1)"),
    ("  latency_ticks: 1", "  latency_ticks: 9", "sensors.latency_ticks: value 9 is out of range [0, 8]"),
    ("  latency_ticks: 1", "  latency_ticks: 1.5", "sensors.latency_ticks: expected a whole number, got 1.5"),
    ("  seed: 1", "  seed: -3", "sensors.seed: expected a whole number >= 0, got -3"),
    ("  seed: 1", "  # seed: 1", "sensors.seed: missing key"),
    ("  foot_force_noise: 2.0", "  foot_force_noyse: 2.0", "sensors.foot_force_noyse: unknown key"),
    ("foot_force_offset: [18, 24, 12, 21]", "foot_force_offset: [18, 24, 12]",
     "sensors.foot_force_offset: expected a list of 4 numbers"),
    ("foot_force_gain: [10, 10, 10, 10]", "foot_force_gain: [10, 10, 0, 10]",
     "sensors.foot_force_gain[2]: value 0 is out of range (0, 1000]"),
    ("gyro_noise_density: 2.4e-4", "gyro_noise_density: -1", "sensors.gyro_noise_density: value -1 is out of range"),
    ("foot_force_sensors: true", "foot_force_sensors: no_idea", "sensors.foot_force_sensors: expected true or false"),
    ("sensors:", "sensorz:", "sensorz: unknown key"),
    # ours: the velocity loop of command mode (docs/design.md, "The velocity loop")
    ("velocity_loop:", "velocity_lop:", "velocity_lop: unknown key"),
    ("  heading_gain: 0.3", "", "velocity_loop.heading_gain: missing key"),
    ("  heading_gain: 0.3", "  heading_gain: 0.3\n  heading_gian: 1", "velocity_loop.heading_gian: unknown key"),
    ("  settle_time: 1.5", "  settle_time: -1", "velocity_loop.settle_time: value -1 is out of range [0, 10]"),
    ("  response_time: 0.3", "  response_time: 6", "velocity_loop.response_time: value 6 is out of range [0, 5]"),
    ("  static_walk: true", "", "velocity_loop.static_walk: missing key"),
    ("  enabled: true", "  enabled: sometimes", "velocity_loop.enabled: expected true or false"),
    ("ki: [1.0, 1.0, 1.0]", "ki: [1.0, -1.0, 1.0]", "velocity_loop.ki[1]: value -1 is out of range [0, 20]"),
    ("kp: [0.0, 0.0, 0.0]", "kp: [0.2, 0.2]", "velocity_loop.kp: expected a list of 3 numbers"),
    ("filter_time_constant: 0.5", "filter_time_constant: .nan",
     "velocity_loop.filter_time_constant: value nan is out of range [0, 5]"),
    ("integrator_limit: [0.15, 0.15, 0.5]", "integrator_limit: [0.15, 0.15, 2]",
     "velocity_loop.integrator_limit[2]: value 2 is out of range [0, 1]"),
    # ours: the recovery features of command mode (docs/terrain-and-pushes.md, "Recovery")
    ("recovery:", "recovry:", "recovry: unknown key"),
    ("  placement_limit: 0.05", "", "recovery.placement_limit: missing key"),
    ("  attitude_hold: true", "  attitude_hold: maybe", "recovery.attitude_hold: expected true or false"),
    ("attitude_gain: 1.0", "attitude_gain: -0.5", "recovery.attitude_gain: value -0.5 is out of range [0, 2]"),
    ("attitude_limit: 0.2", "attitude_limit: 0.5", "recovery.attitude_limit: value 0.5 is out of range [0, 0.3]"),
    ("placement_gain: 0.1", "placement_gain: .nan", "recovery.placement_gain: value nan is out of range [0, 1]"),
    ("placement_limit: 0.05", "placement_limit: 0.2",
     "recovery.placement_limit: value 0.2 is out of range [0, 0.1]"),
    ("swing_clearance: 0.04", "swing_clearance: 0.1", "recovery.swing_clearance: value 0.1 is out of range [0, 0.06]"),
    # issue 16 item 9: safety.max_velocity within the step envelope (0.18 m x 2 Hz = 0.36 m/s a leg)
    ("max_velocity: [0.36, 0.3, 0.9]", "max_velocity: [0.4, 0.3, 1.0]",
     "safety.max_velocity[0]: value 0.4 is beyond the step envelope 0.36 m/s (|v_x| alone: the fastest leg "
     "reaches gait.max_step_length 0.18 m x gait.max_frequency 2 Hz = 0.36 m/s; body_controller.frame "
     "front_shoulders)"),
    ("max_velocity: [0.36, 0.3, 0.9]", "max_velocity: [5, 5, 5]",
     "safety.max_velocity[0]: value 5 is beyond the step envelope 0.36 m/s"),
    ("max_velocity: [0.36, 0.3, 0.9]", "max_velocity: [0.36, 0.3, 1.0]",
     "safety.max_velocity[2]: value 1 is beyond the step envelope 0.9068 rad/s (|omega_z| alone"),
    ("max_frequency: 2.0", "max_frequency: 1.9",
     "safety.max_velocity[0]: value 0.36 is beyond the step envelope 0.342 m/s"),
])
def test_bad_config_names_the_key(config_path, old, new, message):
    text = config_path.read_text()
    assert old in text
    with pytest.raises(RuntimeError, match="config '<string>': .*" + __import__("re").escape(message)):
        c.load_config_from_string(text.replace(old, new, 1), str(config_path.parent))


def test_sensors_section_is_read(config_path):
    s = c.load_config(str(config_path)).sensors
    assert s["model"] == "ideal"  # the default: MuJoCo's exact state, the demo unchanged
    assert s["foot_force_offset"] == [18, 24, 12, 21] and s["latency_ticks"] == 1
    s = c.load_config(str(config_path), ["sensors.model=go1", "sensors.foot_force_sensors=false",
                                         "sensors.latency_ticks=3"]).sensors
    assert (s["model"], s["foot_force_sensors"], s["latency_ticks"]) == ("go1", False, 3)


def test_velocity_loop_section_is_read(config_path):
    v = c.load_config(str(config_path)).velocity_loop
    assert v["enabled"] is True  # on by measurement; it acts in command mode only
    assert v["static_walk"] is True  # in both gaits, by measurement
    assert v["path_follower"] is True  # also inside the path follower's pose loop (issue 29)
    assert set(v) == {"enabled", "static_walk", "path_follower", "filter_time_constant", "kp", "ki",
                      "integrator_limit", "heading_gain", "position_gain", "position_hold_speed", "settle_time",
                      "response_time"}
    v = c.load_config(str(config_path),
                      ["velocity_loop.enabled=false", "velocity_loop.static_walk=false",
                       "velocity_loop.kp=[0.1, 0.2, 0.3]"]).velocity_loop
    assert v["enabled"] is False and v["static_walk"] is False and list(v["kp"]) == [0.1, 0.2, 0.3]


def test_recovery_section_is_read(config_path):
    r = c.load_config(str(config_path)).recovery
    assert r["enabled"] is True  # on by measurement; it acts in command mode, trotting, only
    assert r["attitude_hold"] is True and r["step_placement"] is True
    assert r["swing_clearance"] == 0.04
    assert r["attitude_swing_height_only"] is True and r["terrain_following"] is True  # issue 29
    assert set(r) == {"enabled", "attitude_hold", "attitude_gain", "attitude_limit", "attitude_swing_height_only",
                      "step_placement", "placement_gain", "placement_limit", "placement_decided_at",
                      "swing_clearance", "terrain_following", "terrain_time_constant", "terrain_search_depth",
                      "terrain_limit"}
    r = c.load_config(str(config_path), ["recovery.enabled=false", "recovery.placement_gain=0.2"]).recovery
    assert r["enabled"] is False and r["placement_gain"] == 0.2


def test_missing_sensors_section_is_an_error(config_path):
    text = config_path.read_text()
    text = text[:text.index("\nsensors:")]
    with pytest.raises(RuntimeError, match="config '<string>': sensors: missing key"):
        c.load_config_from_string(text, str(config_path.parent))


def test_missing_config_file():
    with pytest.raises(RuntimeError, match="config '/nonexistent.yaml': cannot open"):
        c.load_config("/nonexistent.yaml")


@pytest.mark.parametrize("where", ["top", "model"])
def test_a_list_as_key_is_an_error_naming_the_section(config_path, where):
    # Found by tests/fuzz/fuzz_config: YAML's "? KEY" with a non-scalar key escaped as a bare
    # yaml-cpp "bad conversion" naming neither the file nor the section.
    text = config_path.read_text()
    if where == "top":
        text = "? [a, b]\n: 1\n" + text
    else:
        text = text.replace("  mjcf: scene.xml", "  mjcf: scene.xml\n  ? {x: 1}\n  : 2", 1)
    with pytest.raises(RuntimeError, match=r"config 'x': (\(top level\)|model): a key must be a name"):
        c.load_config_from_string(text, str(config_path.parent), "x")
    with pytest.raises(RuntimeError, match=r"path: a key must be a name"):
        c.load_path_from_string("type: line\n? [a]\n: 1\nfrom_start: true\nspeed: 0.2\n")


def test_max_velocity_is_within_the_step_envelope(config_path):
    """The shipped limits sit within the envelope the gait limits allow; a frame whose envelope is
    wider (body_centre: the rear legs turn about the centre) accepts a larger omega_z."""
    cfg = c.load_config(str(config_path))
    env = np.asarray(c.velocity_envelope(cfg))
    assert np.all(np.asarray(cfg.safety.max_velocity) <= env)
    np.testing.assert_allclose(env[:2], [0.36, 0.36], rtol=1e-15)
    wide = c.load_config(str(config_path),
                         ["body_controller.frame=body_centre", "safety.max_velocity=[0.36, 0.3, 1.5]"])
    assert c.velocity_envelope(wide)[2] > 1.5
