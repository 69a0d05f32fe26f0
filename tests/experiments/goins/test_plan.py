"""A reproduction folder is tied to the contact model its trials ran under."""

import json

import pytest

from grasplab.errors import GraspLabError
from grasplab.experiments.goins.plan import open_folder, plan_study
from grasplab.sim import SceneParams


def test_a_resume_under_another_contact_model_is_refused(tmp_path):
    plan = plan_study(quick=True)
    assert plan.settings["scene"] == SceneParams().to_dict()
    assert open_folder(tmp_path, plan, resume=False) is False
    settings = json.loads((tmp_path / "settings.json").read_text())
    settings["scene"] = {**settings["scene"], "cone": "pyramidal", "impratio": 1.0}  # an earlier model's run
    (tmp_path / "settings.json").write_text(json.dumps(settings))
    with pytest.raises(GraspLabError, match=r"other settings .*\['scene'\] differ"):
        open_folder(tmp_path, plan, resume=True)
