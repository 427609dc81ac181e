"""``WITS_DEMO_PLAN``: a first start makes the demo plan on a synthetic terrain (the default, tested in
test_api.py), or, for a mission's install (``0``), only the admin: no plan, no terrain, before or after
a restart. Anything but 0 or 1 stops the start naming the variable."""
import pytest

from server import Server
from wits.errors import InputError
from wits.settings import Settings


def test_a_mission_install_starts_with_the_admin_alone_and_stays_so_after_a_restart(tmp_path):
    server = Server(tmp_path, WITS_DEMO_PLAN="0")
    try:
        with server.client() as admin:
            assert admin.get("/api/me").json()["username"] == "admin"
            assert admin.get("/api/plans").json() == [] and admin.get("/api/terrains").json() == []
        server.stop()
        server = Server(tmp_path, WITS_DEMO_PLAN="0")
        with server.client() as admin:
            assert admin.get("/api/plans").json() == [] and admin.get("/api/terrains").json() == []
    finally:
        server.stop()


@pytest.mark.parametrize("value", ["yes", "2", "true", "00"])
def test_a_demo_setting_other_than_0_or_1_is_refused_naming_it(value):
    with pytest.raises(InputError) as refused:
        Settings.from_env({"WITS_DEMO_PLAN": value})
    assert refused.value.field == "WITS_DEMO_PLAN"


def test_the_demo_plan_is_made_unless_told_not_to():
    assert Settings.from_env({}).demo_plan is True
    assert Settings.from_env({"WITS_DEMO_PLAN": "1"}).demo_plan is True
    assert Settings.from_env({"WITS_DEMO_PLAN": " "}).demo_plan is True  # empty: unset, as for every WITS_*
    assert Settings.from_env({"WITS_DEMO_PLAN": "0"}).demo_plan is False
