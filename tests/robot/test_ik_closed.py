"""Closed-form IK of the SR4C: seeded round trips, branches, singularities, nearest choice, errors."""

import numpy as np
import pytest
import yaml
from sr4c_table2 import TABLE_2, pose_mm_deg

from controller.errors import IKError
from controller.motion.rotations import pose_to_matrix, rotation_angle
from controller.robot import BRANCH_LABELS, branch_parts
from controller.robot.description import ROBOTS_DIR, parse_description
from controller.robot.kinematics_closed import EXACT_EPS, nearest_turns
from controller.robot.model import RobotModel


def fk_error(robot, q, T, tool=None):
    """Largest position [m] and rotation [rad] error of FK(q) (M, 6) against poses T (M, 4, 4)."""
    pos, rot = [], []
    for start in range(0, len(q), 40_000):
        F = robot.fk(q[start:start + 40_000], tool=tool)
        pos.append(np.linalg.norm(F[:, :3, 3] - T[start:start + 40_000, :3, 3], axis=1))
        rot.append(rotation_angle(F[:, :3, :3], T[start:start + 40_000, :3, :3]))
    return np.concatenate(pos).max(), np.concatenate(rot).max()


def theta5(robot, q):
    return q[..., 4] + robot.dh[4, 3]


# --- the seeded round trip -------------------------------------------------------------------


def conditioning(robot, q):
    """Distance from the nearest singularity, (N, 6) → (N,): the smallest of |sin theta5|, |sin|
    of the elbow's interior angle and the wrist centre's distance from joint 1's axis [m]."""
    psi = np.arctan2(robot.dh[3, 2], robot.dh[2, 0])
    elbow = np.abs(np.sin(q[:, 2] + robot.dh[2, 3] - psi))
    wrist = np.abs(np.sin(theta5(robot, q)))
    w = robot._frames(q)[:, 4, :3, 3]
    return np.minimum(np.minimum(elbow, wrist), np.hypot(w[:, 0], w[:, 1]))


def test_round_trip_of_10000_random_joint_vectors(sr4c, random_joints):
    q = random_joints
    T = sr4c.fk(q)
    cands = sr4c.ik_all(T).candidates
    gap = np.where(cands.valid, np.abs(cands.q - q[:, None]).max(axis=2), np.inf).min(axis=1)
    # Within 1e-5 of a singularity the pose (rounded to doubles by FK) pins the joints down
    # only to about 1e-16 / distance: this seed has one pose 1.8e-7 rad from the stretched
    # elbow, recovered to 1.6e-9 rad. Everywhere else: 1e-9 rad.
    cond = conditioning(sr4c, q)
    regular = cond >= 1e-5
    assert regular.sum() >= 9990
    assert gap[regular].max() <= 1e-9, f"pose {np.argmax(np.where(regular, gap, 0))}: {gap[regular].max():.3g} rad"
    assert np.all(gap[~regular] <= 1e-14 / cond[~regular])
    # FK of every returned solution (all branches, all turns of joints 4 and 6) is the pose.
    n_idx, m_idx = np.nonzero(cands.valid)
    pos, rot = fk_error(sr4c, cands.q[n_idx, m_idx], T[n_idx])
    assert pos <= 1e-9 and rot <= 1e-9
    assert len(n_idx) > 8 * len(q)  # several solutions per pose on average (turns included)
    # Every returned solution is inside the limits.
    assert sr4c.limits.within(cands.q[n_idx, m_idx], tol=1e-9).all()


def test_round_trip_modulo_turns_in_the_branch_form(sr4c, random_joints):
    q = random_joints[:2000]
    branches = sr4c.ik_all(sr4c.fk(q))
    assert branches.q.shape == (2000, 8, 6) and branches.reachable.shape == (2000, 8)
    unwrapped = sr4c.nearest_turns(branches.q, q[:, None, :])
    gap = np.abs(unwrapped - q[:, None]).max(axis=2).min(axis=1)
    regular = conditioning(sr4c, q) >= 1e-5
    assert gap[regular].max() <= 1e-9
    # Every reachable branch lands on the pose; the back shoulder cannot reach every pose.
    assert 0.5 < branches.reachable.mean() < 1.0
    n_idx, b_idx = np.nonzero(branches.reachable)
    pos, rot = fk_error(sr4c, branches.q[n_idx, b_idx], sr4c.fk(q)[n_idx])
    assert pos <= 1e-9 and rot <= 1e-9


def test_ik_all_of_one_pose_matches_the_batch(sr4c, random_joints):
    q = random_joints[:20]
    cands = sr4c.ik_all(sr4c.fk(q)).candidates
    for i in range(len(q)):
        single = sr4c.ik_all(sr4c.fk(q[i])).solutions()
        assert single.shape == cands.solutions(i).shape
        np.testing.assert_allclose(single, cands.solutions(i), atol=1e-12)


def test_base_and_tool_transforms_are_honoured(sr4c, random_joints):
    raw = yaml.safe_load((ROBOTS_DIR / "sr4c.yaml").read_text())
    raw["base"] = [100, 50, 20, 5, -3, 30]
    raw["tool"] = [10, 0, 120, 0, 45, 0]
    robot = RobotModel(parse_description(raw, "mounted.yaml"))
    q = random_joints[:500]
    T = robot.fk(q)
    cands = robot.ik_all(T).candidates
    gap = np.where(cands.valid, np.abs(cands.q - q[:, None]).max(axis=2), np.inf).min(axis=1)
    assert gap.max() <= 1e-9
    # A tool given per call overrides the file's.
    tool = pose_to_matrix(np.array([0.0, 0.05, 0.08, 0.3, 0.0, 0.0]))
    sols = robot.ik_all(robot.fk(q[0], tool=tool), tool=tool).solutions()
    assert np.abs(sols - q[0]).max(axis=1).min() <= 1e-9


# --- branches -----------------------------------------------------------------------------------


def test_branch_labels_describe_the_arm(sr4c, random_joints):
    """front/back, elbow up/down and flip mean what they say, geometrically."""
    branches = sr4c.ik_all(sr4c.fk(random_joints[:300]))
    for b in range(8):
        s, e, w = branch_parts(b)
        assert BRANCH_LABELS[b].split() == [("front", "back")[s], ("up", "down")[e], ("noflip", "flip")[w]]
        q = branches.q[branches.reachable[:, b], b]
        frames = sr4c._frames(q)
        shoulder, elbow = frames[:, 1, :3, 3], frames[:, 2, :3, 3]
        wrist = frames[:, 4, :3, 3]
        # Front: joint 1 faces the wrist centre.
        facing = np.cos(q[:, 0]) * wrist[:, 0] + np.sin(q[:, 0]) * wrist[:, 1]
        assert np.all((facing > 0) if s == 0 else (facing < 0))
        # Up: the elbow lies above the shoulder-to-wrist line (in the arm's vertical plane),
        # wherever that line points away from joint 1's axis (always at the back; in front
        # unless the wrist centre is within a1 = 40 mm of the axis, where the label is kept
        # continuous instead).
        u = wrist - shoulder
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        up = np.array([0.0, 0.0, 1.0]) - u[:, 2:3] * u
        height = np.sum((elbow - shoulder) * up, axis=1)
        outward = facing * (1 if s == 0 else -1) > sr4c.dh[0, 0]
        steep = (np.abs(u[:, 2]) < 0.99) & outward
        assert steep.sum() > 50
        assert np.all((height[steep] > 0) if e == 0 else (height[steep] < 0))
        # No flip: sin(theta5) >= 0.
        assert np.all((np.sin(theta5(sr4c, q)) >= 0) if w == 0 else (np.sin(theta5(sr4c, q)) <= 0))


def test_branch_of_names_the_branch_a_joint_vector_is_on(sr4c, random_joints):
    q = random_joints[:3000]
    branches = sr4c.ik_all(sr4c.fk(q))
    b = sr4c.branch_of(q)
    assert b.shape == (3000,) and set(b) == set(range(8))
    regular = conditioning(sr4c, q) > 1e-6
    got = sr4c.nearest_turns(branches.q[np.arange(3000), b], q)
    assert np.abs(got - q)[regular].max() <= 1e-9
    assert sr4c.branch_of(q[0]) == b[0]
    # And back: every reachable branch solution is labelled with its own index.
    for k in range(8):
        ok = branches.reachable[:, k] & ~branches.singular[:, k]
        assert np.all(sr4c.branch_of(branches.q[ok, k]) == k)


def test_a_branch_is_continuous_along_a_smooth_path(sr4c, random_joints):
    """Hold one branch along a smooth joint path: it reproduces the path, sample by sample."""
    t = np.linspace(0.0, 1.0, 400)[:, None]
    rng = np.random.default_rng(7)
    seen = set()
    for q0 in random_joints[:400]:
        path = q0 + t * rng.uniform(-0.4, 0.4, 6)
        if not sr4c.limits.within(path).all():  # joint windows wrap outside the limits only
            continue
        T = sr4c.fk(path)
        branches = sr4c.ik_all(T, q_ref=path)
        if branches.singular[:, :].any() or np.abs(np.sin(theta5(sr4c, branches.q))).min() < 0.05:
            continue
        b = int(np.argmin(np.abs(sr4c.nearest_turns(branches.q[0], q0) - q0).max(axis=1)))
        q_b = branches.q[:, b]
        steps = np.abs(np.diff(q_b, axis=0))
        steps[:, [3, 5]] = np.minimum(steps[:, [3, 5]], 2 * np.pi - steps[:, [3, 5]])
        assert steps.max() < 0.01  # no jump between neighbouring samples (modulo turns of 4, 6)
        unwrapped = sr4c.nearest_turns(q_b, path)
        assert np.abs(unwrapped - path).max() <= 1e-9
        seen.add(b)
        if len(seen) == 8:
            break
    assert seen == set(range(8))


# --- singularities ------------------------------------------------------------------------------


@pytest.mark.parametrize("delta", [0.0, 1e-13, 1e-10, 1e-7, 1e-4])
def test_wrist_singularity_gives_finite_flagged_answers(sr4c, delta):
    q = np.radians([20.0, -10.0, 40.0, 35.0, 90.0, -50.0])
    q[4] += delta  # SR4C: theta5 = q5 - 90 deg, axes 4 and 6 align at q5 = 90 deg
    T = sr4c.fk(q)
    ref = q.copy()
    branches = sr4c.ik_all(T, q_ref=ref)
    assert np.all(np.isfinite(branches.q))
    b = int(np.argmin(np.abs(sr4c.nearest_turns(branches.q, q) - q).max(axis=1)))
    assert branches.singular_wrist[b]
    ok = branches.reachable
    pos, rot = fk_error(sr4c, branches.q[ok], np.repeat(T[None], ok.sum(), axis=0))
    assert pos <= 1e-9 and rot <= 1e-9
    # q4 + q6 is well defined and recovered; q4 alone only to 1e-16 / sin(theta5), and where
    # that is no information at all (|sin theta5| < 1e-10) joint 4 keeps the reference.
    got = sr4c.nearest_turns(branches.q[b], q)
    assert abs(got[3] + got[5] - q[3] - q[5]) <= 1e-9
    np.testing.assert_allclose(got[[0, 1, 2, 4]], q[[0, 1, 2, 4]], atol=1e-9)
    if delta < EXACT_EPS:
        assert got[3] == pytest.approx(ref[3], abs=1e-12)
    else:
        assert abs(got[3] - q[3]) <= 1e-15 / delta
    # ik picks a solution and does not raise; ik_all lists q itself given it as the reference.
    tol = 1e-9 if delta < EXACT_EPS else 1e-15 / delta
    assert np.abs(sr4c.ik_nearest(T, q) - q).max() < tol
    assert np.abs(sr4c.ik_all(T, q_ref=q).solutions() - q).max(axis=1).min() < tol


@pytest.mark.parametrize("delta", [0.0, 1e-12, 1e-8, 1e-5])
def test_elbow_singularity_gives_finite_flagged_answers(sr4c, delta):
    # Stretched forearm: the elbow's interior angle is 0 at q3 = atan2(d4, a3) - offset3.
    q3 = np.arctan2(sr4c.dh[3, 2], sr4c.dh[2, 0]) - sr4c.dh[2, 3] + delta
    q = np.array([0.3, -0.4, q3, 0.5, 0.7, -0.2])
    T = sr4c.fk(q)
    branches = sr4c.ik_all(T)
    assert np.all(np.isfinite(branches.q))
    b = int(np.argmin(np.abs(sr4c.nearest_turns(branches.q, q) - q).max(axis=1)))
    assert branches.singular_elbow[b] and branches.reachable[b]
    assert np.abs(sr4c.nearest_turns(branches.q[b], q) - q).max() < 1e-6
    pos, rot = fk_error(sr4c, branches.q[branches.reachable], np.repeat(T[None], branches.reachable.sum(), 0))
    assert pos <= 1e-9 and rot <= 1e-9


@pytest.mark.parametrize("rho", [0.0, 1e-11, 1e-6])
def test_shoulder_singularity_gives_finite_flagged_answers(sr4c, rho):
    R = pose_to_matrix(np.array([0, 0, 0, 0.4, 0.2, -0.3]))[:3, :3]
    wrist = np.array([rho, 0.0, 0.75])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = wrist + sr4c.dh[5, 2] * R[:, 2]  # the flange is d6 beyond the wrist centre
    ref = np.array([0.25, 0.0, 0.0, 0.0, 0.0, 0.0])
    branches = sr4c.ik_all(T, q_ref=ref)
    assert np.all(np.isfinite(branches.q))
    assert branches.singular_shoulder.all() and branches.reachable.any()
    pos, rot = fk_error(sr4c, branches.q[branches.reachable], np.repeat(T[None], branches.reachable.sum(), 0))
    assert pos <= 1e-9 and rot <= 1e-9
    if rho < 1e-10:
        np.testing.assert_allclose(branches.q[:, 0], 0.25)  # joint 1 keeps the reference
    with pytest.raises(IKError, match="only reachable at a singularity") as info:
        sr4c.ik_nearest(T, ref, reject_singular=True)
    assert info.value.reason == "singular"


def test_unreachable_branches_are_finite_and_flagged(sr4c):
    T = pose_mm_deg((900, 0, 400, 0, 0, 0))
    branches = sr4c.ik_all(T)
    assert not branches.reachable.any()
    assert np.all(np.isfinite(branches.q))
    assert len(sr4c.ik_all(T).solutions()) == 0


# --- the nearest solution, and why there is none -------------------------------------------------


def test_ik_returns_the_table_row_when_started_near_it(sr4c):
    for name, cart, joints in TABLE_2:
        if name == "P2":
            continue
        q = sr4c.ik_nearest(pose_mm_deg(cart), np.radians(joints))
        assert np.degrees(np.abs(q - np.radians(joints))).max() < 0.05, name


def test_ik_minimises_the_weighted_distance_of_formula_62(sr4c, random_joints):
    rng = np.random.default_rng(3)
    for q_true in random_joints[:30]:
        T = sr4c.fk(q_true)
        q_near = rng.uniform(sr4c.limits.lower, sr4c.limits.upper)
        w = rng.uniform(0.1, 10.0, 6)
        q = sr4c.ik_nearest(T, q_near, weights=w)
        all_q = sr4c.ik_all(T).solutions()
        dist = np.sqrt(np.sum(w * (all_q - q_near) ** 2, axis=1))
        assert np.sqrt(np.sum(w * (q - q_near) ** 2)) == pytest.approx(dist.min(), abs=1e-12)
        assert sr4c.limits.within(q)
    # The weights matter: a heavy joint 1 keeps the shoulder where it is.
    T = pose_mm_deg(TABLE_2[0][1])
    start = np.radians([10, 0, 0, 0, 150, 0])
    heavy = sr4c.ik_nearest(T, start, weights=[1000, 1, 1, 1, 1, 1])
    plain = sr4c.ik_nearest(T, start, weights=[1, 1, 1, 1, 1000, 1])
    assert abs(heavy[0] - start[0]) < abs(plain[0] - start[0])


def test_out_of_reach_says_so(sr4c):
    with pytest.raises(IKError) as info:
        sr4c.ik_nearest(pose_mm_deg((1200, 0, 700, 0, 0, 0)), sr4c.home)
    err = info.value
    assert err.reason == "unreachable" and err.joint is None
    assert "(1200.00, 0.00, 700.00, 0.00, 0.00, 0.00) mm/deg is out of reach" in str(err)
    assert "the arm reaches 2.8 to 632.8 mm" in str(err)


@pytest.mark.parametrize("joints, joint, text", [
    ((0, -150, 0, 0, 30, 0), 2, "J2 = -150.00 deg, outside its limits [-130, 80] deg"),
    ((0, 0, -90, 0, 30, 0), 3, "J3 = -90.00 deg, outside its limits [-70, 160] deg"),
    ((0, 60, -80, 0, -50, 0), 5, "J5 = -50.00 deg, outside its limits [-30, 200] deg"),
])
def test_out_of_limits_names_the_joint(sr4c, joints, joint, text):
    T = sr4c.fk(np.radians(joints))
    assert len(sr4c.ik_all(T).solutions()) == 0
    with pytest.raises(IKError) as info:
        sr4c.ik_nearest(T, sr4c.home)
    assert info.value.reason == "joint_limit" and info.value.joint == joint
    assert "is reachable but every one of its 8 solutions breaks a joint limit" in str(info.value)
    assert text in str(info.value)


def test_bad_arguments_are_value_errors_with_the_shape(sr4c):
    T = sr4c.fk(sr4c.home)
    with pytest.raises(ValueError, match=r"T must be a \(4, 4\) or \(N, 4, 4\) world2tcp pose, got shape \(3, 3\)"):
        sr4c.ik_all(np.eye(3))
    with pytest.raises(ValueError, match=r"q_near must be 6 finite joint values \[rad\], got shape \(5,\)"):
        sr4c.ik_nearest(T, np.zeros(5))
    with pytest.raises(ValueError, match="weights must be 6 finite numbers >= 0"):
        sr4c.ik_nearest(T, sr4c.home, weights=[1, 1, 1, -1, 1, 1])
    with pytest.raises(ValueError, match=r"q_ref must have shape \(6,\), \(1, 6\) or \(1, 8, 6\)"):
        sr4c.ik_all(T, q_ref=np.zeros(3))
    with pytest.raises(ValueError, match="NaN"):
        sr4c.ik_all(np.full((4, 4), np.nan)).solutions()
    sheared = np.repeat(T[None], 3, axis=0)
    sheared[2, 0, 1] += 0.01
    with pytest.raises(ValueError, match=r"T\[2\] is not a rigid transform"):
        sr4c.ik_all(sheared)



@pytest.mark.parametrize("entry, delta", [((0, 1), 0.01), ((3, 2), 0.01), ((3, 3), -0.01)])
def test_one_pose_and_a_batch_are_checked_alike(sr4c, entry, delta):
    """One (4, 4) pose is checked in plain floats, a batch per Gram entry: both refuse a shear or
    a wrong last row with the same message, and every IK entry point refuses it."""
    T = sr4c.fk(sr4c.home)
    bad = T.copy()
    bad[entry] += delta
    for call in (sr4c.ik_all, lambda P: sr4c.ik_all(P).candidates, lambda P: sr4c.ik_all(P).solutions(),
                 lambda P: sr4c.ik_nearest(P, sr4c.home)):
        with pytest.raises(ValueError, match=r"^T is not a rigid transform .* off by \d"):
            call(bad)
    batch = np.stack([T, T, bad, T])
    with pytest.raises(ValueError, match=r"^T\[2\] is not a rigid transform .* off by \d"):
        sr4c.ik_all(batch)
    batch[2] = T
    batch[1, 2, 3] = np.inf
    with pytest.raises(ValueError, match="NaN or infinite"):
        sr4c.ik_all(batch).candidates
    batch[1] = T
    assert sr4c.ik_all(batch).q.shape == (4, 8, 6)


def test_a_nan_or_infinity_in_any_entry_of_a_pose_is_refused(sr4c):
    T = sr4c.fk(sr4c.home)
    for i in range(4):
        for j in range(4):
            for bad in (np.nan, np.inf, -np.inf):
                one = T.copy()
                one[i, j] = bad
                with pytest.raises(ValueError, match="NaN or infinite"):
                    sr4c.ik_all(one)
                with pytest.raises(ValueError, match="NaN or infinite"):
                    sr4c.ik_all(np.stack([T, one]))

def test_nearest_turns_moves_only_joints_4_and_6():
    q = np.radians([170.0, 10.0, 20.0, 170.0, 30.0, -175.0])
    ref = np.radians([-170.0, 10.0, 20.0, -170.0, 30.0, 540.0])
    out = nearest_turns(q, ref)
    np.testing.assert_allclose(np.degrees(out), [170.0, 10.0, 20.0, -190.0, 30.0, 545.0])
    assert nearest_turns(np.zeros((3, 8, 6)), np.zeros(6)).shape == (3, 8, 6)


def test_one_pose_path_gives_the_batch_answers(sr4c, random_joints):
    """ik_branches of one (4, 4) pose runs a plain-float copy of the batch maths: same results,
    regular, singular (wrist, elbow, shoulder) and unreachable poses alike."""
    q = random_joints[:300].copy()
    q[0, 4] = np.pi / 2  # wrist singular
    q[1, 2] = np.arctan2(sr4c.dh[3, 2], sr4c.dh[2, 0]) - sr4c.dh[2, 3]  # elbow stretched
    T = sr4c.fk(q)
    R = pose_to_matrix(np.array([0, 0, 0, 0.4, 0.2, -0.3]))[:3, :3]
    T[2, :3, :3] = R
    T[2, :3, 3] = np.array([0.0, 0.0, 0.75]) + sr4c.dh[5, 2] * R[:, 2]  # wrist centre on axis 1
    T[3, :3, 3] += [0.8, 0.0, 0.0]  # out of reach
    q_ref = q + 0.1
    batch = sr4c.ik_all(T, q_ref=q_ref)
    for i in range(len(q)):
        one = sr4c.ik_all(T[i], q_ref=q_ref[i])
        diff = (one.q - batch.q[i] + np.pi) % (2 * np.pi) - np.pi  # equal up to a window edge
        assert np.abs(diff).max() <= 1e-12, f"pose {i}"
        for flag in ("reachable", "singular_wrist", "singular_elbow", "singular_shoulder"):
            np.testing.assert_array_equal(getattr(one, flag), getattr(batch, flag)[i], err_msg=f"{flag} {i}")
    assert batch.singular_wrist[0].any() and batch.singular_elbow[1].any()
    assert batch.singular_shoulder[2].all() and not batch.reachable[3].any()
