"""Write shared-schemas/ from the pydantic models: openapi.json and one JSON Schema per model.

    python scripts/gen_schemas.py            # regenerate
    python scripts/gen_schemas.py --check    # exit 1 if a committed file is stale (CI)

The TypeScript types (frontend/src/api/schema.d.ts) are generated from openapi.json by
openapi-typescript; `make schemas` runs both steps, and --check covers both files.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "shared-schemas"
TYPES = ROOT / "frontend" / "src" / "api" / "schema.d.ts"


def models():
    from wits.accounts import schema as accounts
    from wits.commands.schema import CommandSequence
    from wits.detect import Suggestion, Thresholds
    from wits.drives import schema as drives
    from wits.interchange import PlanDocument
    from wits.jobs.schema import DriveSent
    from wits.plans import status_schema
    from wits.plans import detection, payloads, repair, schema, simulation
    from wits.rover.geometry import RoverGeometry
    from wits.terrains import schema as terrains

    return [RoverGeometry, schema.PlanSettings, schema.PlanCreate, schema.PlanUpdate, schema.Plan, schema.HazardIn,
            schema.Hazard, schema.Waypoint, schema.WaypointsIn, schema.Change, terrains.SyntheticTerrainIn,
            terrains.TerrainOut, terrains.TileMatrixSet, schema.SimulateIn, schema.ImportResult, PlanDocument,
            detection.DetectIn, detection.DetectOut, Suggestion, Thresholds, repair.RepairIn, repair.Proposal,
            simulation.Simulation, simulation.SimulationSamples, simulation.Segment, simulation.Violation,
            simulation.Turn, simulation.SimulationSummary, payloads.HazardWrite, payloads.Deleted,
            payloads.PlanDeleted, payloads.Waypoints, payloads.Member, payloads.MemberRemoved, payloads.PlanEvent,
            accounts.Session, accounts.LoggedOut, accounts.User, accounts.Token, accounts.NewToken,
            accounts.IssuedToken, accounts.Revoked, CommandSequence, status_schema.PlanStatus,
            status_schema.ApprovalIn, status_schema.SendIn, DriveSent,
            drives.Drive, drives.DriveDetail, drives.DriveDeleted, drives.DriveComparison, drives.SlipFit,
            drives.Prediction, drives.TraverseTrack, drives.ContinueIn]


def openapi() -> dict:
    from wits.api import create_app
    from wits.settings import Settings

    with tempfile.TemporaryDirectory() as tmp:
        settings = Settings(data_dir=Path(tmp), database_url=f"sqlite:///{tmp}/schema.db")
        app = create_app(settings, announce=lambda _message: None)
        doc = app.openapi()
        app.state.engine.dispose()
    return doc


def render(doc) -> str:
    return json.dumps(doc, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def generate(out: Path, types: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "openapi.json").write_text(render(openapi()))
    for model in models():
        (out / f"{model.__name__}.schema.json").write_text(render(model.model_json_schema()))
    types.parent.mkdir(parents=True, exist_ok=True)
    tool = ROOT / "frontend" / "node_modules" / ".bin" / "openapi-typescript"
    subprocess.run([str(tool), str(out / "openapi.json"), "-o", str(types)], check=True, capture_output=True)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    if not args.check:
        generate(OUT, TYPES)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        fresh, fresh_types = Path(tmp) / "schemas", Path(tmp) / "schema.d.ts"
        generate(fresh, fresh_types)
        stale = [p.name for p in sorted(fresh.iterdir())
                 if not (OUT / p.name).exists() or (OUT / p.name).read_text() != p.read_text()]
        stale += [p.name for p in sorted(OUT.glob("*.json")) if not (fresh / p.name).exists()]
        if not TYPES.exists() or TYPES.read_text() != fresh_types.read_text():
            stale.append(str(TYPES.relative_to(ROOT)))
    if stale:
        print("stale generated files (run `make schemas` and commit): " + ", ".join(stale), file=sys.stderr)
        return 1
    print("generated schemas and types are current")
    return 0


if __name__ == "__main__":
    sys.exit(main())
