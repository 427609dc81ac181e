"""``import wits`` is cheap: heavy modules load where they are used (wits.lazy), and every public name
still resolves to what it was.

Each check runs in a fresh interpreter, because this test process has imported everything already.
"""
import json
import subprocess
import sys

import pytest

HEAVY = ["numba", "scipy", "rasterio", "fastapi", "sqlalchemy", "httpx", "boto3"]


def loaded_after(statement: str) -> set[str]:
    """The HEAVY top-level packages in ``sys.modules`` after running ``statement`` in a new interpreter."""
    code = f"import sys, json\n{statement}\nprint(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}})))"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    return set(json.loads(run.stdout.splitlines()[-1])) & set(HEAVY)


@pytest.mark.parametrize("statement, allowed", [
    ("import wits", set()),
    ("import wits.cli; wits.cli._parser()", set()),  # what `wits --help` does before it prints
    ("import wits.errors, wits.version", set()),
    ("import wits.rovers; wits.rovers.get('m2020')", set()),
    ("import wits.client", {"httpx"}),  # the client speaks HTTP, and nothing else
    ("from wits.plans.simulation import Simulation", set()),
])
def test_light_imports_load_no_heavy_package(statement, allowed):
    assert loaded_after(statement) <= allowed


def test_the_server_loads_no_route_search_until_a_repair():
    """A server imports the web stack and what its first start needs, not scipy's graphs and trees."""
    code = ("import sys, json, wits.api.app\n"
            "print(json.dumps(sorted(m for m in sys.modules if m.startswith(('scipy.sparse', 'scipy.spatial', "
            "'wits.route')))))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout.splitlines()[-1]) == []


@pytest.mark.parametrize("package", ["wits", "wits.rover", "wits.traverse", "wits.terrain", "wits.detect",
                                     "wits.route"])
def test_every_public_name_resolves_and_is_listed(package):
    import importlib
    import types

    module = importlib.import_module(package)
    for name in module.__all__:
        value = getattr(module, name)
        assert value is not None and name in dir(module), name
        assert isinstance(value, types.ModuleType) == (name in {"rovers", "export"}), name
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        getattr(module, "nothing_here")


def test_the_lazy_names_are_the_objects_of_their_modules():
    import wits
    from wits.client.core import Client
    from wits.detect.hazards import detect_hazards
    from wits.terrain.grid import Terrain
    from wits.traverse.drive import simulate

    assert (wits.Terrain, wits.simulate, wits.detect_hazards, wits.Client) == (Terrain, simulate, detect_hazards,
                                                                               Client)
    import wits.traverse

    assert wits.traverse.simulate is simulate  # a function, not a module of that name
