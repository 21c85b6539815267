#!/usr/bin/env python3
"""Rewrite a grainline recording with another MCAP writer (the Python `mcap` package).

Usage: scripts/foreign-mcap.py IN.mcap OUT.mcap [--compression lz4|zstd|none]
                               [--no-index] [--chunk-size BYTES]

Makes a venv in the user's cache dir (`$XDG_CACHE_HOME/grainline/foreign-mcap-venv`,
default ~/.cache/...) with `mcap` when it is missing, reads IN with the package's reader
and writes every schema, channel, message (file order, sequence numbers kept) and
metadata record (the `grainline.index` one too, whose chunk offsets are then stale, as
any generic tool leaves them) into OUT with the package's writer: chunks compressed as
asked, message indexes and the summary's indexes present, or none with `--no-index`.
`grainline inspect`/`verify` must read the result. The fixtures
tests/golden/foreign-*.mcap are made with it (see tests/golden/README.md).
"""
import os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pyenv  # noqa: E402

CACHE = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
VENV = os.path.join(CACHE, "grainline", "foreign-mcap-venv")
PACKAGES = ["mcap==1.6.0", "lz4", "zstandard"]


def ensure_packages():
    pyenv.ensure(["mcap", "lz4", "zstandard"], PACKAGES, VENV, "foreign-mcap")


def main():
    args = sys.argv[1:]
    if len(args) < 2 or args[0].startswith("-"):
        sys.exit(__doc__)
    src, dst, rest = args[0], args[1], args[2:]
    compression, index, chunk = "lz4", True, 64 * 1024
    while rest:
        a = rest.pop(0)
        if a == "--compression" and rest:
            compression = rest.pop(0)
        elif a == "--no-index":
            index = False
        elif a == "--chunk-size" and rest:
            chunk = int(rest.pop(0))
        else:
            sys.exit(f"foreign-mcap: unknown argument {a!r}\n{__doc__}")
    if os.path.exists(dst):
        sys.exit(f"foreign-mcap: {dst} exists (refusing to replace it)")
    ensure_packages()
    from mcap.reader import make_reader
    from mcap.writer import CompressionType, IndexType, Writer

    kinds = {"lz4": CompressionType.LZ4, "zstd": CompressionType.ZSTD, "none": CompressionType.NONE}
    if compression not in kinds:
        sys.exit(f"foreign-mcap: compression must be lz4, zstd or none, not {compression!r}")
    with open(src, "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
        messages = list(reader.iter_messages(log_time_order=False))
    with open(dst, "xb") as out:
        w = Writer(
            out,
            chunk_size=chunk,
            compression=kinds[compression],
            index_types=IndexType.ALL if index else IndexType.NONE,
            use_summary_offsets=index,
        )
        w.start(profile=header.profile, library="python mcap (scripts/foreign-mcap.py)")
        for name, data in metadata:
            w.add_metadata(name, data)
        schemas, channels = {}, {}
        for schema, channel, m in messages:
            if schema.id not in schemas:
                schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = w.register_channel(
                    channel.topic, channel.message_encoding, schemas[schema.id], channel.metadata
                )
            w.add_message(channels[channel.id], m.log_time, m.data, m.publish_time, m.sequence)
        w.finish()
    print(f"{dst}: {len(messages)} messages, {compression} chunks of {chunk} bytes, "
          f"{'with' if index else 'without'} indexes")


if __name__ == "__main__":
    main()
