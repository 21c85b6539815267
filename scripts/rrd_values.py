"""Values of one entity of an .rrd file, keyed by step, read with the Python rerun-sdk's own
decoder (rerun.experimental.RrdReader); run it with the virtualenv's python.

  rrd_values.py struct ENTITY FILE   a decoded struct column, e.g. Rerun's import of a
                                     grainline MCAP (`grainline.ChainStep:message`):
                                     {step: {field: value}}; fails on raw message bytes
  rrd_values.py scalars ENTITY FILE  a grainline Scalars series: {step: [values]}
"""
import json
import sys

from rerun.experimental import RrdReader

mode, entity, path = sys.argv[1], "/" + sys.argv[2].lstrip("/"), sys.argv[3]
out = {}
for chunk in RrdReader(path).stream():
    if chunk.entity_path != entity or chunk.is_static:
        continue
    batch = chunk.to_record_batch()
    names = batch.schema.names
    if mode == "struct":
        col = next((n for n in names if n.endswith(":message")), None)
        if col is None:
            continue
        for cell in batch.column(col).to_pylist():
            if not isinstance(cell, list) or not cell or not isinstance(cell[0], dict):
                sys.exit(f"{entity}: {col} is not decoded into fields: {str(cell)[:80]}")
            fields = cell[0]
            out[str(fields.get("step", fields.get("event")))] = fields
    else:
        if "step" not in names or "Scalars:scalars" not in names:
            continue
        for step, values in zip(batch.column("step").to_pylist(),
                                batch.column("Scalars:scalars").to_pylist()):
            out[str(step)] = values
json.dump(out, sys.stdout)
