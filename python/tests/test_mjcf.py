"""The MJCF export loaded in MuJoCo: M(q), the bias forces C(q,q̇)q̇ + G(q) and the swing-foot
position agree with our dynamics (core/src/dynamics.rs, model.rs) to 1e-9 relative at random
states. Contact is not compared: MuJoCo's soft contact is not eq. (2)."""

import mujoco
import numpy as np
import pytest

import biped

TOL = 1e-9


def rel(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(np.max(np.abs(b)), 1e-300)


def full_mass_matrix(m, d):
    """MuJoCo's M(q) as a dense matrix (mj_fullM changed its arguments in MuJoCo 4)."""
    full = np.zeros((m.nv, m.nv))
    if hasattr(d, "qM"):
        mujoco.mj_fullM(m, full, d.qM)
    else:
        mujoco.mj_fullM(m, d, full)
    return full


@pytest.fixture(scope="module")
def mj():
    m = mujoco.MjModel.from_xml_string(biped.export_mjcf())
    return m, mujoco.MjData(m)


def test_structure_is_table1_with_limited_motors(mj):
    m, _ = mj
    assert m.nq == m.nv == 7 and m.nu == 4
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(m.njnt)]
    assert names == ["x_c", "y_c", "th_st0", "th_st1", "th_st2", "th_sw2", "th_sw1"]
    masses = [m.body(n).mass[0] for n in ["shank_st", "thigh_st", "torso", "thigh_sw", "shank_sw"]]
    assert masses == [2.792, 6.546, 28.212, 6.546, 2.792]
    assert np.all(m.actuator_ctrlrange == [[-150.0, 150.0]] * 4)
    assert np.all(m.actuator_gear[:, 0] == 1.0)


def test_mass_matrix_bias_and_swing_foot_match_at_random_states(mj):
    m, d = mj
    rng = np.random.default_rng(20161)
    foot = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "foot_sw")
    worst = {"M": 0.0, "bias": 0.0, "foot": 0.0}
    for _ in range(50):
        q = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(-1.2, 1.2, 5)])
        qd = rng.uniform(-3, 3, 7)
        d.qpos[:] = q
        d.qvel[:] = qd
        mujoco.mj_forward(m, d)
        full = full_mass_matrix(m, d)
        ours = biped.dynamics(q, qd)
        worst["M"] = max(worst["M"], rel(full, ours["M"]))
        worst["bias"] = max(worst["bias"], rel(d.qfrc_bias, ours["bias"]))
        xz = d.site_xpos[foot][[0, 2]]
        worst["foot"] = max(worst["foot"], rel(xz, ours["points"]["foot_sw"]))
        assert d.site_xpos[foot][1] == 0.0  # planar
    assert all(v <= TOL for v in worst.values()), worst


def test_cli_writes_the_same_file(cli, tmp_path):
    out = tmp_path / "biped.xml"
    js, _, _ = cli.run("model", "--mjcf", str(out))
    assert out.read_text() == biped.export_mjcf()
    assert js["mjcf"] == str(out)


def test_export_writes_a_file_and_follows_the_preset(tmp_path):
    p = tmp_path / "w.xml"
    text = biped.export_mjcf(p, sets={"taumax": 80.0})
    assert p.read_text() == text and 'ctrlrange="-80 80"' in text
    with pytest.raises(ValueError):
        biped.export_mjcf(sets=["mto=-1"])
