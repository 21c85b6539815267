#!/usr/bin/env python3
"""Independent read of a grainline recording with the Python `mcap` package.

Usage: scripts/check-mcap.py FILE.mcap [--grainline PATH]

Installs `mcap` and `mcap-protobuf-support` (into target/check-mcap-venv) when they are
missing, decodes every channel through the protobuf schemas stored in the file (no
grainline code involved), and checks counts, time span, keyframes, the scene message and a
few decoded step messages against `grainline inspect --json`. Exit 0 when all agree.
"""
import json, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pyenv  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.path.join(ROOT, "target", "check-mcap-venv")
PACKAGES = ["mcap==1.6.0", "mcap-protobuf-support==0.6.0"]


def ensure_packages():
    pyenv.ensure(["mcap", "mcap_protobuf"], PACKAGES, VENV, "check-mcap")


def main():
    ensure_packages()
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    args = sys.argv[1:]
    exe = os.path.join(ROOT, "target", "release", "grainline")
    if "--grainline" in args:
        i = args.index("--grainline")
        exe = args[i + 1]
        del args[i : i + 2]
    if len(args) != 1:
        sys.exit(__doc__)
    path = args[0]
    info = json.loads(subprocess.check_output([exe, "inspect", "--json", path]))
    topic = "/gas/event" if info["kind"] == "gas" else "/chain/step"
    index_key = "event" if info["kind"] == "gas" else "step"

    counts, steps, keyframes = {}, [], []
    scene = None
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schema_encodings = {s.encoding for s in summary.schemas.values()} if summary else set()
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == topic:
                steps.append(decoded)
            elif channel.topic == "/run/keyframe":
                keyframes.append((decoded.index, len(decoded.state)))
            elif channel.topic == "/run/scene":
                scene = decoded

    problems = []

    def check(what, ours, theirs):
        if ours != theirs:
            problems.append(f"{what}: python mcap reads {ours!r}, grainline inspect says {theirs!r}")

    check("schema encodings", schema_encodings, {"protobuf"})
    for c in info["channels"]:
        check(f"messages on {c['topic']}", counts.get(c["topic"], 0), c["messages"])
    fr = info["frames"]
    check("step messages", len(steps), fr["count"])
    if steps:
        check("first step", getattr(steps[0], index_key), fr["first_index"])
        check("last step", getattr(steps[-1], index_key), fr["last_index"])
        check("time span", [steps[0].t, steps[-1].t], info["time_span"])
    check("keyframes", keyframes, [(k["index"], k["bytes"]) for k in info["keyframes"]])
    check("scene seed", scene.seed if scene else None, info["seed"])
    check("scene toml", scene.scene_toml if scene else None, info["scene_toml"])
    check("metadata seed", metadata.get("grainline", {}).get("seed"), str(info["seed"]))

    # Decode a few step messages and compare every field with grainline's own decoding.
    picks = sorted({0, len(steps) // 3, len(steps) // 2, len(steps) - 1}) if steps else []
    picks = [steps[i] for i in picks]
    flags = sum([["--frame", str(getattr(s, index_key))] for s in picks], [])
    ours = json.loads(subprocess.check_output([exe, "inspect", "--json", path, *flags]))["frames_at"]
    kinds = ["Collision", "WallLeft", "WallRight", "Step"]
    for py_msg, rust in zip(picks, ours):
        rust = rust["Gas"] if "Gas" in rust else rust["Chain"]
        for field, value in rust.items():
            got = getattr(py_msg, field)
            if field == "kind":
                got = kinds[got]
            check(f"{index_key} {rust[index_key]} field {field}", got, value)

    print(json.dumps({"file": path, "counts": counts, "decoded_checked": len(picks), "problems": problems}, indent=2))
    if problems:
        sys.exit(1)


if __name__ == "__main__":
    main()
