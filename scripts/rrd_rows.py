"""Rows per entity from `rerun rrd print` (stdin): one "entity rows" line each, sorted.

A chunk line looks like
  Chunk(chunk_…) with 100 rows (2.5 KiB) - /chain/energy - data columns: [Scalars:scalars]
Chunks holding only series styles (SeriesLines:*, logged once, static) are not data rows.
"""
import re
import sys
from collections import Counter

LINE = re.compile(r"^Chunk\(\S+\) with (\d+) rows .* - (/\S*) - data columns: \[(.*)\]\s*$")
rows = Counter()
for line in sys.stdin:
    m = LINE.match(line.strip())
    if not m:
        continue
    n, entity, columns = int(m.group(1)), m.group(2).lstrip("/"), m.group(3)
    cols = [c.strip() for c in columns.split(",") if c.strip()]
    if cols and all(c.startswith("SeriesLines:") for c in cols):
        continue
    rows[entity] += n
for entity in sorted(rows):
    print(entity, rows[entity])
