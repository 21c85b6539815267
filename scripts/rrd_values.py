"""Values of one entity from `rerun rrd print -vvv` (stdin), keyed by step.

  rrd_values.py struct ENTITY   rows whose cell is a decoded struct, e.g. Rerun's import of a
                                grainline MCAP: `[{step: 1, t: 0.001, energy: 0.5, …`; prints
                                one JSON object {step: {field: value}} of the fields shown
  rrd_values.py scalars ENTITY  a grainline Scalars series: {step: [values]}

A cell the printer cut short ("…") keeps the fields shown; the last of them ends in "…"
(its digits are a prefix of the value).
"""
import json
import re
import sys

mode, entity = sys.argv[1], "/" + sys.argv[2].lstrip("/")
HEADER = re.compile(r"^Chunk\(\S+\) with \d+ rows .* - (/\S*) -")
PAIR = re.compile(r"(\w+): (-?[0-9][0-9.eE+-]*|\w+)")
out = {}
current = None
columns = None
for raw in sys.stdin:
    line = raw.strip()
    m = HEADER.match(line)
    if m:
        current, columns = m.group(1), None
        continue
    if current != entity or not line.startswith("│ │"):
        continue
    cells = [c.strip(" │") for c in line.strip("│ ").split("┆")]
    if cells[0] == "RowId":
        columns = cells
        continue
    if not cells[0].startswith("row_") or columns is None:
        continue
    row = dict(zip(columns, cells))
    if mode == "struct":
        col = next((c for c in columns if c.endswith(":message")), None)
        if col is None:  # not the message chunk (e.g. the channel's properties)
            continue
        data = row[col]
        if not data.startswith("[{"):
            sys.exit(f"{entity}: cell is not a decoded struct: {data[:60]}")
        pairs = PAIR.findall(data.split("…")[0])
        if "…" in data and pairs:  # the last field shown may be cut short: mark it
            pairs[-1] = (pairs[-1][0], pairs[-1][1] + "…")
        fields = dict(pairs)
        key = fields.get("step") or fields.get("event")
        out[key] = fields
    else:
        if "step" not in row or "Scalars:scalars" not in row:  # the static style chunk
            continue
        values = row["Scalars:scalars"].strip("[]")
        out[row["step"]] = [float(v) for v in values.split(",") if v.strip()]
json.dump(out, sys.stdout)
