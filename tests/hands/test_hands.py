import json
import warnings

import numpy as np
import pytest

from grasplab.errors import HandError
from grasplab.hands import (Grasp, GraspNotice, barrett_hand, get_hand, load_hand_json, parallel_jaw, read_grasps,
                            write_grasps)


def test_barrett_description():
    h = barrett_hand()
    k = h.kinematics()
    assert set(h.closing_joints) == {"f1_prox", "f1_dist", "f2_prox", "f2_dist", "f3_prox", "f3_dist"}
    assert h.spread_joints == ("f1_spread", "f2_spread")
    assert k.joint_range("f1_prox") == pytest.approx((0.0, 2.44))
    assert k.joint_range("f1_dist") == pytest.approx((0.0, 0.84))
    assert k.joint_range("f1_spread") == pytest.approx((0.0, np.pi))
    assert k.model.body_subtreemass[1] == pytest.approx(0.98, abs=1e-6)  # BH8-282: 0.98 kg


def test_barrett_kinematics_spread_and_coupling():
    h = barrett_hand()
    k = h.kinematics()
    q = h.joint_values(spread=np.pi / 2, preshape=[0.0, 0.0, 0.0])
    fk = k.forward(q)
    # at 90 deg spread F1 and F2 oppose each other across x
    assert fk["f1_proximal"][0] == pytest.approx([-0.075, 0.0, 0.02], abs=1e-9)
    assert fk["f2_proximal"][0] == pytest.approx([0.075, 0.0, 0.02], abs=1e-9)
    # coupling: distal = 0.344 proximal
    q = h.joint_values(0.0, [1.0, 1.0, 1.0])
    assert q["f3_dist"] == pytest.approx(0.84 / 2.44)
    # fingertip of a straight open finger is proximal + distal length above the knuckle
    fk = k.forward(h.joint_values(0.0))
    assert fk["f3_distal"][0][2] == pytest.approx(0.02 + 0.07)
    geoms = k.geoms(h.joint_values(0.0))
    assert {g.finger for g in geoms} == {"palm", "f1", "f2", "f3"}


def test_barrett_closing_moves_fingertips_inward():
    h = barrett_hand()
    k = h.kinematics()
    open_ = k.forward(h.joint_values(0.0, [0, 0, 0]))["f3_distal"][0]
    closed = k.forward(h.joint_values(0.0, [1.2, 1.2, 1.2]))["f3_distal"][0]
    assert closed[1] < open_[1]  # F3 (at +y) closes towards -y


def test_bad_spread_and_preshape():
    h = barrett_hand()
    with pytest.raises(HandError, match="spread"):
        h.joint_values(4.0)
    with pytest.raises(HandError, match="preshape needs 3"):
        h.joint_values(0.0, [0.1])
    with pytest.raises(HandError, match="outside"):
        h.joint_values(0.0, [3.0, 0.0, 0.0])


def test_parallel_jaw_and_get_hand():
    pj = parallel_jaw()
    k = pj.kinematics()
    fk = k.forward({"left": 0.01, "right": 0.01})
    gap = fk["right_finger"][0][0] - fk["left_finger"][0][0]
    assert gap == pytest.approx(0.08 + 0.01 - 0.02)
    assert get_hand("barrett").name == "barrett"
    with pytest.raises(HandError, match="barrett"):
        get_hand("shadow")


def test_user_mjcf_hand(tmp_path):
    (tmp_path / "claw.xml").write_text("""<mujoco><compiler angle="radian"/><worldbody>
      <body name="base"><geom type="box" size="0.03 0.03 0.01" pos="0 0 -0.01"/>
        <body name="jaw" pos="0.03 0 0"><joint name="j" type="hinge" axis="0 1 0" range="0 1.5"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.06" size="0.008"/></body></body>
    </worldbody><actuator><motor joint="j"/></actuator></mujoco>""")
    desc = {"name": "claw", "mjcf": "claw.xml", "root": "base",
            "closing": [{"joint": "j", "speed": 1.0, "force_limit": 0.5, "finger": "jaw"}],
            "fingers": {"jaw": ["jaw"]}, "preshape_joints": ["j"]}
    (tmp_path / "claw.json").write_text(json.dumps(desc))
    h = load_hand_json(tmp_path / "claw.json")
    assert h.closing_joints == ("j",)
    assert h.kinematics().model.nu == 0  # the file's actuators are dropped
    desc["closing"][0]["joint"] = "nope"
    (tmp_path / "bad.json").write_text(json.dumps(desc))
    with pytest.raises(HandError, match="nope"):
        load_hand_json(tmp_path / "bad.json")


def test_grasp_quaternion_policy():
    g = Grasp("a", "soda_can", [0, 0, 0.1], [1, 0, 0, 0])
    assert g.quaternion.tolist() == [1, 0, 0, 0]
    with pytest.warns(GraspNotice, match="normalised"):
        g = Grasp("b", "soda_can", [0, 0, 0.1], [1.02, 0, 0, 0])
    assert np.linalg.norm(g.quaternion) == pytest.approx(1.0)
    with pytest.raises(HandError, match="norm"):
        Grasp("c", "soda_can", [0, 0, 0.1], [0.1, 0.2, 0.3, 0.1])
    with pytest.raises(HandError, match="position"):
        Grasp("d", "soda_can", [0, 0], [1, 0, 0, 0])


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_grasp_table_roundtrip(tmp_path, suffix):
    rng = np.random.default_rng(1)
    grasps = []
    for i in range(5):
        q = rng.standard_normal(4)
        grasps.append(Grasp(f"g{i}", "soda_can", rng.standard_normal(3) * 0.1, q / np.linalg.norm(q),
                            spread=0.3 * i, preshape=None if i % 2 else (0.1, 0.2, 0.3)))
    path = write_grasps(grasps, tmp_path / f"t{suffix}")
    back = read_grasps(path)
    assert back == grasps


def test_grasp_table_errors(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("grasp_id,object,x,y,z,qw,qx,qy,qz,spread\na,can,0,0,0,1,0,0,0,0\na,can,0,0,0,1,0,0,0,0\n")
    with pytest.raises(HandError, match="duplicate"):
        read_grasps(p)
    p.write_text("grasp_id,object,x,y\na,can,0,0\n")
    with pytest.raises(HandError, match="lacks columns"):
        read_grasps(p)
    p.write_text("grasp_id,object,x,y,z,qw,qx,qy,qz,spread\na,can,zero,0,0,1,0,0,0,0\n")
    with pytest.raises(HandError, match="row 1"):
        read_grasps(p)
    p.write_text("grasp_id,object,x,y,z,qw,qx,qy,qz,spread\na,can,10,0,0,1,0,0,0,0\n")
    assert read_grasps(p, units="mm")[0].position[0] == pytest.approx(0.01)


def test_grasp_from_row_inverts_to_row():
    g = Grasp("g", "soda_can", [0.01, -0.02, 0.1], [0.5, 0.5, -0.5, 0.5], spread=0.4, preshape=(0.1, 0.2, 0.3))
    assert Grasp.from_row(g.to_row()) == g
    row = g.to_row()
    assert Grasp.from_row({**row, "preshape": float("nan")}).preshape is None  # an empty Parquet/CSV cell
    assert Grasp.from_row({k: v for k, v in row.items() if k != "preshape"}).preshape is None
    assert Grasp.from_row({**row, "preshape": [0.1, 0.2, 0.3]}) == g
    mm = Grasp.from_row({**row, "x": 10.0, "y": -20.0, "z": 100.0}, scale=0.001)
    assert np.allclose(mm.position, g.position)
    with pytest.raises(HandError, match=r"^grasp 'g': lacks columns \['qz'\]"):
        Grasp.from_row({k: v for k, v in row.items() if k != "qz"})
    with pytest.raises(HandError, match="^table row 3: non-numeric"):
        Grasp.from_row({**row, "x": "left"}, where="table row 3")
    with pytest.raises(HandError, match="preshape 'a;b'"):
        Grasp.from_row({**row, "preshape": "a;b"})
