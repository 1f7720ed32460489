"""Writes the JSON schemas of the Foxglove messages rotcal logs (src/mcap_log/schemas/), made
from Foxglove's published message definitions (the `foxglove-schemas-protobuf` package on
PyPI) with the conventions of Foxglove's JSON encoding: times and durations as {sec, nsec},
bytes as base64 strings, enums as integers (a `oneOf` of named constants), nested messages
inline, every array with `items` and every object with `properties`.

    python3 scripts/foxglove_schemas.py          # rewrite the files
    python3 scripts/foxglove_schemas.py --check  # exit 1 if a file differs (the tests do this)
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path
from typing import Any

# The messages rotcal writes.
MESSAGES = ["FrameTransforms", "SceneUpdate", "PointCloud", "JointStates"]
OUT = Path(__file__).resolve().parents[1] / "src" / "mcap_log" / "schemas"

TIME = {
    "type": "object",
    "title": "time",
    "properties": {
        "sec": {"type": "integer", "minimum": 0},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
    },
}
DURATION = {
    "type": "object",
    "title": "duration",
    "properties": {
        "sec": {"type": "integer"},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
    },
}


def field_schema(field: Any) -> dict[str, Any]:
    from google.protobuf.descriptor import FieldDescriptor as F

    if field.message_type is not None:
        name = field.message_type.full_name
        element = TIME if name == "google.protobuf.Timestamp" else DURATION if name == "google.protobuf.Duration" else message_schema(field.message_type)
    elif field.enum_type is not None:
        element = {
            "title": field.enum_type.full_name,
            "oneOf": [{"title": v.name, "const": v.number} for v in field.enum_type.values],
        }
    elif field.type in (F.TYPE_DOUBLE, F.TYPE_FLOAT):
        element = {"type": "number"}
    elif field.type in (F.TYPE_UINT32, F.TYPE_UINT64, F.TYPE_FIXED32, F.TYPE_FIXED64):
        element = {"type": "integer", "minimum": 0}
    elif field.type in (F.TYPE_INT32, F.TYPE_INT64, F.TYPE_SINT32, F.TYPE_SINT64, F.TYPE_SFIXED32, F.TYPE_SFIXED64):
        element = {"type": "integer"}
    elif field.type == F.TYPE_BOOL:
        element = {"type": "boolean"}
    elif field.type == F.TYPE_STRING:
        element = {"type": "string"}
    elif field.type == F.TYPE_BYTES:
        element = {"type": "string", "contentEncoding": "base64"}
    else:  # pragma: no cover - Foxglove's messages use no other type
        raise ValueError(f"unsupported field type {field.type} of {field.full_name}")
    return {"type": "array", "items": element} if field.is_repeated else element


def message_schema(descriptor: Any) -> dict[str, Any]:
    return {
        "title": descriptor.full_name,
        "type": "object",
        "properties": {f.name: field_schema(f) for f in descriptor.fields},
    }


def schemas() -> dict[str, str]:
    """File name -> JSON text of every schema rotcal logs."""
    out = {}
    for name in MESSAGES:
        module = importlib.import_module(f"foxglove_schemas_protobuf.{name}_pb2")
        descriptor = getattr(module, name).DESCRIPTOR
        out[f"{descriptor.full_name}.json"] = json.dumps(message_schema(descriptor), indent=1) + "\n"
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    args = parser.parse_args()
    stale = []
    for file, text in schemas().items():
        path = OUT / file
        if args.check:
            if not path.is_file() or path.read_text() != text:
                stale.append(file)
        else:
            OUT.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    if stale:
        print("out of date:", ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
