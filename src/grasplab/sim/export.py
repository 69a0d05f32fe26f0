"""One grasp as a MuJoCo scene file, or as an offscreen picture."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import mujoco
import numpy as np

from grasplab.errors import SimError
from grasplab.geometry import ObjectModel
from grasplab.geometry.transforms import compose, quat_rotate
from grasplab.hands import Grasp, Hand
from grasplab.sim.scene import Scene, SceneParams

__all__ = ["scene_xml", "write_scene", "render_grasp"]


def scene_xml(hand: Hand, obj: ObjectModel, grasp: Grasp, params: SceneParams = SceneParams(),
              joint_values: Mapping[str, float] | None = None) -> str:
    """MJCF text of the scene with the hand at ``grasp`` (preshape applied, object at rest).

    Opens in MuJoCo's viewer: ``python -m mujoco.viewer --mjcf scene.xml``.

    Args:
        joint_values: hand joint name -> value [rad or m] overriding the preshape's (e.g. an
            autograsp result's closed fingers); names must be the hand's joints.
    """
    hp, hq = compose(obj.rest_pos, obj.rest_quat, grasp.position, grasp.quaternion)
    spec = Scene(hand, obj, params).spec
    spec.body("arm").pos = list(hp - quat_rotate(hq, [0.0, 0.0, params.wrist_offset]))
    spec.body("wrist").quat = list(hq)
    jv = hand.joint_values(grasp.spread, grasp.preshape)
    if joint_values:
        unknown = sorted(set(joint_values) - set(hand.closing_joints + hand.spread_joints + tuple(hand.preshape_joints)))
        if unknown:
            raise SimError(f"hand {hand.name!r} has no joints {unknown}; its joints: "
                           f"{', '.join(hand.closing_joints + hand.spread_joints)}")
        jv.update({k: float(v) for k, v in joint_values.items()})
    for name, val in jv.items():
        spec.joint("hand/" + name).ref = 0.0
    model = spec.compile()
    data = mujoco.MjData(model)
    for name, val in jv.items():
        data.qpos[model.jnt_qposadr[model.joint("hand/" + name).id]] = val
    key = spec.add_key(name="grasp", qpos=data.qpos.tolist(), ctrl=[0.0] * model.nu)
    ctrl = np.zeros(model.nu)
    for s in hand.spread:
        ctrl[model.actuator(f"spread_{s.joint}").id] = jv.get(s.joint, 0.0)
    key.ctrl = ctrl.tolist()
    return spec.to_xml()


def write_scene(hand: Hand, obj: ObjectModel, grasp: Grasp, out: str | Path, params: SceneParams = SceneParams()) -> Path:
    """Write :func:`scene_xml` to ``out`` (load keyframe "grasp" to see the preshape)."""
    out = Path(out)
    out.write_text(scene_xml(hand, obj, grasp, params))
    return out


def render_grasp(hand: Hand, obj: ObjectModel, grasp: Grasp, out: str | Path, width: int = 640, height: int = 480,
                 params: SceneParams = SceneParams(), joint_values: Mapping[str, float] | None = None) -> Path:
    """Render the grasp offscreen to a PNG (the hand at its preshape, or at ``joint_values``,
    as for :func:`scene_xml`).

    Uses ``MUJOCO_GL`` if set, else tries EGL then OSMesa.

    Raises:
        SimError: no OpenGL backend could make a context (the message says what to install).
    """
    xml_text = scene_xml(hand, obj, grasp, params, joint_values)
    tried = [os.environ["MUJOCO_GL"]] if os.environ.get("MUJOCO_GL") else ["egl", "osmesa"]
    errors = []
    for backend in tried:
        img = _try_render(xml_text, backend, width, height, errors)
        if img is not None:
            break
    else:
        raise SimError(
            "no OpenGL backend for offscreen rendering (tried " + ", ".join(tried) + "): " + "; ".join(errors)
            + ". Install EGL (apt-get install libegl1 libgl1) or OSMesa (apt-get install libosmesa6) and set MUJOCO_GL."
        )
    from PIL import Image

    out = Path(out)
    Image.fromarray(img).save(out)
    return out


def _try_render(xml_text: str, backend: str, width: int, height: int, errors: list):
    import subprocess
    import sys
    import tempfile

    # A failed GL backend can poison the process, so each try runs in a child process.
    with tempfile.TemporaryDirectory() as tmp:
        xml = Path(tmp) / "scene.xml"
        xml.write_text(xml_text)
        png = Path(tmp) / "img.npy"
        code = (
            "import numpy as np, mujoco, sys\n"
            f"m = mujoco.MjModel.from_xml_path({str(xml)!r}); d = mujoco.MjData(m)\n"
            "mujoco.mj_resetDataKeyframe(m, d, 0); mujoco.mj_forward(m, d)\n"
            f"r = mujoco.Renderer(m, {int(height)}, {int(width)}); r.update_scene(d, camera='front')\n"
            f"np.save({str(png)!r}, r.render())\n"
        )
        env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
        res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
        if res.returncode != 0 or not png.exists():
            last = (res.stderr.strip().splitlines() or ["failed"])[-1]
            errors.append(f"{backend}: {last}")
            return None
        return np.load(png)
