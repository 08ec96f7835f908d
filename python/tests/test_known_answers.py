"""rfulab's Python API against independently known answers (closed forms and planted values)."""

import math

import numpy as np
import pytest

import rfulab
from conftest import qangle, qaxis, qconj, qmul, qrot

G_UP = np.array([0.0, 0.0, 9.81])  # specific force of a sensor at rest, in W (ENU) [m/s^2]
M_W = 50.0 * np.array([0.0, math.cos(math.radians(60)), -math.sin(math.radians(60))])  # [uT]

# Tolerances with their reason.
INTEGRATION_TOL_RAD = 1e-6  # exact sensor readings of a constant rate: only rounding over 1000 steps
PLANT_TOL_RAD = 1e-9  # algebra on exact inputs (compositions, decompositions)


def constant_rotation(axis, rate_rad_s, n=1000, dt=0.01):
    """Sensor turning at a constant rate about a fixed axis from the level, North-facing pose: the exact
    q_WS(t) = exp(rate t axis / 2) and the ideal readings (at rest otherwise)."""
    t = np.arange(n) * dt
    q_WS = qaxis(axis, rate_rad_s * t)
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    gyr = np.tile(rate_rad_s * axis, (n, 1))
    acc = qrot(qconj(q_WS), np.tile(G_UP, (n, 1)))
    mag = qrot(qconj(q_WS), np.tile(M_W, (n, 1)))
    return t, gyr, acc, mag, q_WS


@pytest.mark.parametrize("name", rfulab.filter_names())
def test_filter_constant_rate_gives_closed_form_quaternion(name):
    # Level and North-facing at t = 0, so TRIAD gives E = W; the readings are exact, so every filter must
    # follow q_WS(t) = [cos(w t / 2), sin(w t / 2) axis] (6D filters too: heading starts at 0).
    for axis in ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]):
        t, gyr, acc, mag, q_WS = constant_rotation(axis, 0.7)
        q_ES = rfulab.estimate_orientation(t, gyr, acc, mag, filter=name)
        assert q_ES.shape == (len(t), 4)
        assert np.max(qangle(q_ES, q_WS)) < INTEGRATION_TOL_RAD, (name, axis)


def test_streaming_filter_matches_batch_sample_by_sample():
    t, gyr, acc, mag, _ = constant_rotation([0.3, -0.5, 0.8], 1.1, n=200)
    rng = np.random.default_rng(3)
    gyr = gyr + rng.normal(0, 0.05, gyr.shape)
    batch = rfulab.estimate_orientation(t, gyr, acc, mag, filter="mahony")
    f = rfulab.Filter("mahony")
    assert f.name == "mahony"
    stream = np.array([f.update(gyr[i], acc[i], mag[i], 0.0 if i == 0 else t[i] - t[i - 1]) for i in range(len(t))])
    np.testing.assert_array_equal(stream, batch)
    f.reset()
    np.testing.assert_array_equal(f.q_ES, [1.0, 0.0, 0.0, 0.0])


def test_filter_parameters_are_keyword_arguments():
    # Madgwick with beta = 0 is pure strapdown: with a gyroscope off by a constant rate it turns by exactly the
    # integral of what it measures, whatever the (exact) accelerometer and field say; the default beta pulls it back.
    t, gyr, acc, mag, q_WS = constant_rotation([0.0, 0.0, 1.0], 0.5, n=300)
    off = gyr + np.array([0.0, 0.0, 0.02])
    strap = rfulab.estimate_orientation(t, off, acc, mag, filter="madgwick", beta=0.0)
    expected = qaxis([0.0, 0.0, 1.0], 0.52 * t)
    assert np.max(qangle(strap, expected)) < INTEGRATION_TOL_RAD
    default = rfulab.estimate_orientation(t, off, acc, mag, filter="madgwick")
    assert qangle(default[-1:], expected[-1:])[0] > 1e-3
    f = rfulab.Filter("madgwick_6d", beta=0.0)
    stream = np.array([f.update(off[i], acc[i], mag[i], 0.0 if i == 0 else t[i] - t[i - 1]) for i in range(len(t))])
    assert np.max(qangle(stream, expected)) < INTEGRATION_TOL_RAD
    rows = {r["key"]: r for r in rfulab.filter_params("yi2018")}
    assert rows["blend"]["choices"] == ["linear", "slerp"] and rows["c2"]["default"] == 0.1
    with pytest.raises(ValueError, match=r"^madgwick: unknown parameter 'betta' \(known: beta\)$"):
        rfulab.Filter("madgwick", betta=1)
    with pytest.raises(ValueError, match=r"^madgwick.beta: value -1 is outside \[0, 100\]$"):
        rfulab.estimate_orientation(t, gyr, acc, mag, filter="madgwick", beta=-1)


def test_quaternion_conventions():
    q_AB = qaxis([0, 0, 1], math.pi / 2)
    # v_A = q_AB v_B: B's x axis is A's y axis after a quarter turn about z.
    np.testing.assert_allclose(rfulab.rotate(q_AB, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-15)
    q_BC = qaxis([1, 0, 0], 0.3)
    np.testing.assert_allclose(rfulab.quat_multiply(q_AB, q_BC), qmul(q_AB, q_BC), atol=1e-15)
    np.testing.assert_allclose(rfulab.quat_from_axis_angle([0, 0, 2], math.pi / 2), q_AB, atol=1e-15)
    assert rfulab.angle_between(q_AB, -q_AB) == pytest.approx(0.0, abs=1e-15)
    assert rfulab.rotation_angle(q_BC) == pytest.approx(0.3, abs=1e-15)
    np.testing.assert_allclose(rfulab.rotation_vector(q_BC), [0.3, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(rfulab.quat_to_order(q_BC, "xyzw"), [*q_BC[1:], q_BC[0]], atol=0)
    np.testing.assert_allclose(rfulab.quat_from_order([*q_BC[1:], q_BC[0]], "xyzw"), q_BC, atol=1e-16)
    # ZXY intrinsic: R = Rz(a1) Rx(a2) Ry(a3).
    a = np.array([0.4, -0.2, 0.7])
    q = qmul(qmul(qaxis([0, 0, 1], a[0]), qaxis([1, 0, 0], a[1])), qaxis([0, 1, 0], a[2]))
    np.testing.assert_allclose(rfulab.cardan(q, "ZXY"), a, atol=PLANT_TOL_RAD)
    np.testing.assert_allclose(rfulab.quat_from_cardan(a, "ZXY"), q, atol=PLANT_TOL_RAD)
    # ENU -> NED: (x, y, z)_NED = (y, x, -z)_ENU; a sensor aligned with ENU has NED's orientation q_NED,ENU.
    q_ned = rfulab.convert_world_orientation([1.0, 0, 0, 0], "enu", "ned")
    np.testing.assert_allclose(rfulab.rotate(q_ned, [1.0, 2.0, 3.0]), [2.0, 1.0, -3.0], atol=1e-15)
    # Series in, series out; a single value pairs with every sample.
    qs = qaxis([0, 1, 0], np.linspace(0, 1, 5))
    assert rfulab.quat_multiply(qs, q_AB).shape == (5, 4)
    np.testing.assert_allclose(rfulab.rotation_angle(qs), np.linspace(0, 1, 5), atol=1e-15)


def test_joint_angles_of_planted_relative_rotation():
    rng = np.random.default_rng(7)
    n = 50

    def random_q(m):
        q = rng.normal(size=(m, 4))
        return q / np.linalg.norm(q, axis=1, keepdims=True)

    flex, add, rot = np.radians(30.0), np.radians(-8.0), np.radians(5.0)
    # Hip: ZXY decomposed as is. Knee: flexion is the negated Z angle.
    cases = {"hip": (flex, add, rot), "knee": (-flex, add, rot)}
    for joint, (z, x, y) in cases.items():
        q_BpBd = qmul(qmul(qaxis([0, 0, 1], z), qaxis([1, 0, 0], x)), qaxis([0, 1, 0], y))
        np.testing.assert_allclose(rfulab.joint_angles_from_quat(joint, q_BpBd), [flex, add, rot], atol=PLANT_TOL_RAD)
        np.testing.assert_allclose(rfulab.quat_from_joint_angles(joint, [flex, add, rot]) * np.sign(q_BpBd[0]),
                                   q_BpBd, atol=PLANT_TOL_RAD)
        # Through estimates: pick everything but q_EdSd at random, then q_EdSd so that
        # (q_EpSp q_SpBp)* q_EpEd q_EdSd q_SdBd = q_BpBd.
        q_EpSp, q_SpBp, q_EpEd, q_SdBd = random_q(n), random_q(1)[0], random_q(1)[0], random_q(1)[0]
        q_EdSd = qmul(qmul(qmul(qmul(qconj(q_EpEd), q_EpSp), q_SpBp), q_BpBd), qconj(q_SdBd))
        angles = rfulab.joint_angles(joint, q_EpSp, q_SpBp, q_EpEd, q_EdSd, q_SdBd)
        assert angles.shape == (n, 3)
        np.testing.assert_allclose(angles, np.tile([flex, add, rot], (n, 1)), atol=1e-8)


def test_planted_joint_axis_recovered():
    # A hinge: S2 turns relative to S1 about j1_S1 by theta(t); the rates then differ along the axis only.
    rng = np.random.default_rng(11)
    n, dt = 1500, 0.01
    t = np.arange(n) * dt
    j1 = np.array([0.2, 0.9, -0.3]) / np.linalg.norm([0.2, 0.9, -0.3])
    q0 = qaxis([0.5, -0.2, 0.8], 1.1)  # q_S1S2 at theta = 0
    theta = 0.8 * np.sin(2 * np.pi * 0.7 * t)
    dtheta = 0.8 * 2 * np.pi * 0.7 * np.cos(2 * np.pi * 0.7 * t)
    gyr1 = np.column_stack([np.sin(1.3 * t + 0.2), np.cos(0.9 * t), np.sin(2.1 * t + 1.0)]) * 1.5
    q_S1S2 = qmul(qaxis(j1, theta), q0)
    gyr2 = qrot(qconj(q_S1S2), gyr1 + dtheta[:, None] * j1)
    j2 = qrot(qconj(q0), j1)
    r = rfulab.identify_joint_axis(gyr1, gyr2, j1_hint_S1=j1, j2_hint_S2=j2)
    assert r["status"] == "ok"
    assert r["residual"] == "gyr"
    assert math.degrees(math.acos(min(1.0, r["j1_S1"] @ j1))) < 0.01
    assert math.degrees(math.acos(min(1.0, r["j2_S2"] @ j2))) < 0.01
    del rng


def test_planted_alignment_recovered():
    # Static upright posture: the specific force is +Y_B g; functional flexion: the rate is along Z_B.
    q_SB = qaxis([0.3, 0.4, -0.6], 0.9)
    n = 300
    t = np.arange(n) * 0.01
    acc = np.tile(qrot(q_SB, [0.0, 9.81, 0.0]), (n, 1))
    gyr = qrot(q_SB, [0.0, 0.0, 1.0]) * (2.0 * np.sin(2 * np.pi * t))[:, None]
    z_hint = qrot(q_SB, [0.1, 0.0, 1.0])
    r = rfulab.align_segment(acc, gyr, z_hint)
    assert r["status"] == "ok"
    assert qangle(r["q_SB"], q_SB) < 1e-6


def planted_pair(q_E1E2, n=1500, dt=0.01):
    """Two sensors at one point (the joint centre) moving together with a varying acceleration, each with its
    own reference frame: E1 = W and q_E2S2 = q_E1E2* q_WS2, ideal readings."""
    t = np.arange(n) * dt
    q_WS1 = qmul(qaxis([0, 0, 1], 0.6 * np.sin(0.9 * t)), qaxis([1, 0.2, 0], 0.4 * np.sin(1.7 * t)))
    q_WS2 = qmul(q_WS1, qaxis([0, 0, 1], 0.5 + 0.7 * np.sin(1.3 * t)))
    a_W = np.column_stack([3 * np.sin(2.3 * t), 2 * np.cos(1.9 * t), 1.5 * np.sin(3.1 * t)])
    f_W = a_W + G_UP
    acc1, acc2 = qrot(qconj(q_WS1), f_W), qrot(qconj(q_WS2), f_W)
    mag1, mag2 = qrot(qconj(q_WS1), np.tile(M_W, (n, 1))), qrot(qconj(q_WS2), np.tile(M_W, (n, 1)))
    gyr = np.zeros((n, 3))  # not read by the methods checked here beyond its shape
    return dict(t_s=t, q_E1S1=q_WS1, q_E2S2=qmul(qconj(q_E1E2), q_WS2), gyr1=gyr, gyr2=gyr, acc1=acc1,
                acc2=acc2, mag1_uT=mag1, mag2_uT=mag2), q_WS1, q_WS2


def test_planted_rfu_correction_recovered():
    q_E1E2 = qmul(qaxis([0, 0, 1], math.radians(35)), qaxis([1, 0, 0], math.radians(4)))
    pair, q_WS1, q_WS2 = planted_pair(q_E1E2)
    # The ideal correction of the simulation is the planted one at every sample.
    ideal = rfulab.ideal_correction(pair["q_E1S1"], q_WS1, q_WS2, pair["q_E2S2"])
    assert np.max(qangle(ideal, q_E1E2)) < 1e-7
    none = rfulab.estimate_correction("none", **pair)
    np.testing.assert_array_equal(none["q_E1E2"], np.tile([1.0, 0, 0, 0], (len(pair["t_s"]), 1)))
    # multi_vector tracks the correction with a Kalman filter on the pair's vectors (specific force, field)
    # seen in both frames: on exact data it converges to the planted correction, tilt included, as the
    # prior's share (identity) decays (the second half: measured 8.8e-5 rad with the default random walk).
    half = len(pair["t_s"]) // 2
    for method in ("multi_vector", "multi_vector_smooth"):
        r = rfulab.estimate_correction(method, **pair, r1_S1=np.zeros(3), r2_S2=np.zeros(3))
        assert r["status"] == "ok"
        assert np.max(qangle(r["q_E1E2"][half:], q_E1E2)) < 1e-3, method
    # heading (Laidig 2017) corrects the heading alone: a planted heading offset is recovered once it has
    # locked on (the second half).
    q_heading = qaxis([0, 0, 1], math.radians(35))
    pair, _, _ = planted_pair(q_heading)
    late = rfulab.estimate_correction("heading", **pair)["q_E1E2"][half:]
    assert np.degrees(np.max(qangle(late, q_heading))) < 0.01


def test_rfu_stream_of_causal_method_matches_batch():
    q_E1E2 = qaxis([0, 0, 1], math.radians(-20))
    pair, _, _ = planted_pair(q_E1E2, n=400)
    batch = rfulab.estimate_correction("yi2021", **pair)
    s = rfulab.RfuStream("yi2021")
    keys = ["q_E1S1", "q_E2S2", "gyr1", "gyr2", "acc1", "acc2", "mag1_uT", "mag2_uT"]
    stream = np.array([s.update(pair["t_s"][i], *[pair[k][i] for k in keys]) for i in range(len(pair["t_s"]))])
    np.testing.assert_allclose(stream, batch["q_E1E2"], atol=1e-15)
    assert s.status == batch["status"]
    names = rfulab.rfu_method_names()
    assert [m["name"] for m in rfulab.rfu_methods()] == names and "yi2021" in names
