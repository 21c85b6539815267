#!/usr/bin/env python3
"""Every way a user can lose a recording or crash a run, tried against the release binary.

Usage: scripts/fault-matrix.sh [--quick]   (builds, makes a venv, mounts a small tmpfs as root)

Prints a table: case, tried, clean outcome, panics, hangs, data lost. A panic is exit 101 or
death by a signal we did not send (SIGABRT from a failed allocation); a hang is a command that
outlived its time limit; data lost counts recordings that a run reported as written but that
do not verify, files clobbered, and — for damaged files — frames that were intact (in chunks
the damage did not touch) but were not recovered. The MCAP layout of the originals (chunk
offsets and how many frames each holds) is parsed here, independently of grainline, with the
`zstandard` package.
"""
import json, os, random, shutil, signal, stat, struct, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pyenv  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.environ.get("GRAINLINE_BIN", os.path.join(ROOT, "target", "release", "grainline"))
VENV = os.path.join(ROOT, "target", "fault-matrix-venv")
PACKAGES = ["zstandard", "lz4", "mcap==1.6.0"]
QUICK = "--quick" in sys.argv
ONLY = next((a.split("=", 1)[1].split(",") for a in sys.argv if a.startswith("--only=")), None)
ROWS = []


def ensure_packages():
    pyenv.ensure(["zstandard", "lz4", "mcap"], PACKAGES, VENV, "fault-matrix")


class Result:
    def __init__(self, code, out, err, hung, secs):
        self.code, self.out, self.err, self.hung, self.secs = code, out, err, hung, secs

    @property
    def panicked(self):
        return (not self.hung) and (
            self.code == 101 or (self.code is not None and self.code < 0) or "panicked" in self.err
        )

    def json(self):
        try:
            return json.loads(self.out)
        except ValueError:
            return None


def gl(args, timeout=60, cwd=None, stdin=subprocess.DEVNULL):
    t0 = time.time()
    p = subprocess.Popen([BIN, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         stdin=stdin, cwd=cwd, env={**os.environ, "GRAINLINE_QUIET": "1"},
                         start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
        return Result(p.returncode, out.decode(errors="replace"), err.decode(errors="replace"),
                      False, time.time() - t0)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
        return Result(None, out.decode(errors="replace"), err.decode(errors="replace"), True,
                      time.time() - t0)


def row(case, tried, clean, panics, hangs, lost, note=""):
    ROWS.append((case, tried, clean, panics, hangs, lost, note))
    print(f"  {case}: {clean}/{tried} clean, {panics} panics, {hangs} hangs, {lost} lost {note}",
          file=sys.stderr, flush=True)


def verifies(path):
    r = gl(["verify", path], timeout=300)
    return r.code == 0 and not r.hung


# ---------------------------------------------------------------- an independent MCAP parse
def chunks(path):
    """[(start, end, frames)] of every chunk record, frames = Message records on /chain/step
    or /gas/event, from the raw bytes (zstd / lz4 / none)."""
    import zstandard
    data = open(path, "rb").read()
    pos, out, frame_channels = 8, [], set()

    def channels(buf):
        p = 0
        while p + 9 <= len(buf):
            op, ln = buf[p], struct.unpack_from("<Q", buf, p + 1)[0]
            body = buf[p + 9:p + 9 + ln]
            if op == 0x04:  # Channel: id u16, schema u16, topic string
                cid = struct.unpack_from("<H", body, 0)[0]
                tl = struct.unpack_from("<I", body, 4)[0]
                topic = body[8:8 + tl].decode()
                if topic in ("/chain/step", "/gas/event"):
                    frame_channels.add(cid)
            p += 9 + ln

    def messages(buf):
        p, n = 0, 0
        while p + 9 <= len(buf):
            op, ln = buf[p], struct.unpack_from("<Q", buf, p + 1)[0]
            if op == 0x05 and struct.unpack_from("<H", buf, p + 9)[0] in frame_channels:
                n += 1
            p += 9 + ln
        return n

    while pos + 9 <= len(data):
        op, ln = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
        body = data[pos + 9:pos + 9 + ln]
        if op == 0x04:
            channels(data[pos:pos + 9 + ln])
        if op == 0x06:
            usize = struct.unpack_from("<Q", body, 16)[0]
            cl = struct.unpack_from("<I", body, 28)[0]
            comp = body[32:32 + cl].decode()
            rl = struct.unpack_from("<Q", body, 32 + cl)[0]
            recs = body[40 + cl:40 + cl + rl]
            if comp == "zstd":
                recs = zstandard.ZstdDecompressor().decompress(recs, max_output_size=usize)
            elif comp == "lz4":
                import lz4.frame
                recs = lz4.frame.decompress(recs)
            channels(recs)
            out.append((pos, pos + 9 + ln, messages(recs)))
        if op == 0x02:  # DataEnd: the summary follows
            break
        pos += 9 + ln
    return out


def frames_of(path):
    r = gl(["inspect", "--json", path], timeout=60)
    v = r.json()
    return (v or {}).get("frames", {}).get("count", 0) if isinstance((v or {}).get("frames"), dict) \
        else (v or {}).get("steps", 0)


# ---------------------------------------------------------------- the cases
def concurrent_writers(tmp):
    tried = clean = panics = hangs = lost = 0
    for trial in range(3):
        path = os.path.join(tmp, f"same-{trial}.mcap")
        procs = [subprocess.Popen([BIN, "run", "chain", "--headless", "--json", "--set",
                                   f"run.t_end={t}", "--record", path],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE)
                 for t in (300, 100)]
        res = [p.communicate(timeout=120) + (p.returncode,) for p in procs]
        tried += 1
        codes = [c for _, _, c in res]
        panics += sum(1 for c in codes if c == 101 or c < 0)
        ok = [c for c in codes if c == 0]
        good = len(ok) == 1 and codes.count(2) == 1 and verifies(path)
        if not verifies(path):
            lost += 1
        clean += good
    row("two runs, one --record path", tried, clean, panics, hangs, lost)


def default_name_race(tmp):
    tried = clean = panics = lost = 0
    for trial in range(3):
        cwd = os.path.join(tmp, f"race-{trial}")
        os.makedirs(cwd)
        procs = [subprocess.Popen([BIN, "run", "chain", "--headless", "--json", "--set",
                                   "run.t_end=20"], cwd=cwd, stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE) for _ in range(8)]
        codes = [p.wait(timeout=120) for p in procs]
        files = sorted(os.listdir(os.path.join(cwd, "sessions", "runs")))
        tried += 1
        panics += sum(1 for c in codes if c == 101 or c < 0)
        bad = [f for f in files if not verifies(os.path.join(cwd, "sessions", "runs", f))]
        lost += len(bad) + max(0, 8 - len(files))
        clean += codes == [0] * 8 and len(files) == 8 and not bad
    row("8 runs at once, default names", tried, clean, panics, 0, lost)


def overwrite(tmp):
    tried = clean = panics = lost = 0
    rec = os.path.join(tmp, "keep.mcap")
    gl(["run", "chain", "--headless", "--set", "run.t_end=5", "--record", rec])
    scene = os.path.join(tmp, "s.toml")
    shutil.copy(os.path.join(ROOT, "sessions", "chain-sonic-b4.toml"), scene)
    other = os.path.join(tmp, "notes.txt")
    open(other, "w").write("my notes\n")
    for target, force in [(rec, False), (scene, False), (scene, True), (other, False),
                          (other, True)]:
        before = open(target, "rb").read()
        r = gl(["run", scene, "--headless", "--set", "run.t_end=5", "--record", target]
               + (["--force"] if force else []))
        tried += 1
        panics += r.panicked
        same = open(target, "rb").read() == before
        lost += not same
        clean += r.code == 2 and same and target.split("/")[-1] in r.err
    before = os.path.getsize(rec)
    r = gl(["run", "chain", "--headless", "--set", "run.t_end=7", "--record", rec, "--force"])
    tried += 1
    clean += r.code == 0 and verifies(rec) and os.path.getsize(rec) != before
    row("--record onto existing files", tried, clean, panics, 0, lost)


def disk_full(tmp):
    tried = clean = panics = lost = 0
    mnt = os.path.join(tmp, "small")
    os.makedirs(mnt)
    mounted = subprocess.call(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", mnt],
                              stderr=subprocess.DEVNULL) == 0
    targets = ["/dev/full"] + ([os.path.join(mnt, "g.mcap")] if mounted else [])
    for t in targets:
        r = gl(["run", "gas", "--headless", "--json", "--set", "run.t_end=2000", "--record", t],
               timeout=120)
        tried += 1
        panics += r.panicked
        v = r.json() or {}
        rec = v.get("recording")
        rec = rec if isinstance(rec, dict) else {}
        said = rec.get("ok") is False and bool(rec.get("error"))
        readable = t == "/dev/full" or gl(["inspect", t]).code in (0, 1)
        lost += not readable
        # /dev/full is refused up front (an existing file that is not a recording); the
        # tmpfs fills up mid-run: the run must fail, say so in its JSON and keep the file.
        clean += (r.code == 2 and "/dev/full" in r.err) if t == "/dev/full" else \
            (r.code not in (0, None) and said and readable)
    if mounted:
        subprocess.call(["umount", mnt])
    row("disk full (/dev/full" + (", 2 MB tmpfs)" if mounted else "; no tmpfs: not root)"),
        tried, clean, panics, 0, lost)


def damage(tmp, kind, n):
    src = os.path.join(tmp, f"orig-{kind}.mcap")
    if not os.path.exists(src):
        gl(["run", "chain", "--headless", "--set", "run.t_end=100", "--set",
            "record.keyframe_every=20000", "--record", src], timeout=120)
    data = open(src, "rb").read()
    layout = chunks(src)
    total = sum(f for _, _, f in layout)
    rng = random.Random(7 if kind == "flip" else 11)
    offsets = sorted(rng.sample(range(8, len(data) - 1), n))
    tried = clean = panics = hangs = lost_cases = 0
    intact_sum = recovered_sum = 0
    for o in offsets:
        bad = os.path.join(tmp, "bad.mcap")
        out = os.path.join(tmp, "rec.mcap")
        for p in (bad, out):
            if os.path.exists(p):
                os.remove(p)
        if kind == "flip":
            b = bytearray(data)
            b[o] ^= 0x5A
            open(bad, "wb").write(b)
            intact = total - sum(f for s, e, f in layout if s <= o < e)
        else:
            open(bad, "wb").write(data[:o])
            intact = sum(f for s, e, f in layout if e <= o)
        rs = [gl(["inspect", bad], timeout=60), gl(["verify", bad], timeout=300),
              gl(["recover", bad, out], timeout=300)]
        tried += 1
        panics += any(r.panicked for r in rs)
        hangs += any(r.hung for r in rs)
        got = frames_of(out) if os.path.exists(out) else 0
        intact_sum += intact
        recovered_sum += min(got, intact)
        lost_cases += got < intact
        clean += not any(r.panicked or r.hung for r in rs) and got >= intact \
            and (not os.path.exists(out) or verifies(out))
    what = "byte flips" if kind == "flip" else "cuts"
    row(f"{what} at {n} offsets", tried, clean, panics, hangs, lost_cases,
        f"(frames recovered {recovered_sum} / intact {intact_sum})")


def foreign(tmp):
    src = os.path.join(tmp, "native.mcap")
    gl(["run", "gas", "--headless", "--set", "gas.grains=100", "--set", "gas.length=100",
        "--set", "run.t_end=100", "--record", src])
    from mcap.reader import make_reader
    from mcap.writer import Writer, CompressionType, IndexType
    tried = clean = panics = 0
    for comp, name in [(CompressionType.LZ4, "lz4"), (CompressionType.NONE, "none"),
                       (CompressionType.ZSTD, "zstd")]:
        for index in (True, False):
            dst = os.path.join(tmp, f"foreign-{name}-{index}.mcap")
            with open(src, "rb") as f, open(dst, "wb") as g:
                reader = make_reader(f)
                w = Writer(g, compression=comp, use_chunking=True,
                           index_types=IndexType.ALL if index else IndexType.NONE)
                w.start(profile="", library="python mcap")
                summ = reader.get_summary()
                sids, cids = {}, {}
                for sid, s in summ.schemas.items():
                    sids[sid] = w.register_schema(s.name, s.encoding, s.data)
                for cid, c in summ.channels.items():
                    cids[cid] = w.register_channel(c.topic, c.message_encoding,
                                                   sids.get(c.schema_id, 0), c.metadata)
                for m in reader.iter_metadata():
                    w.add_metadata(m.name, m.metadata)
                for _, ch, msg in reader.iter_messages(log_time_order=False):
                    w.add_message(cids[ch.id], msg.log_time, msg.data, msg.publish_time,
                                  msg.sequence)
                w.finish()
            r = gl(["verify", dst], timeout=120)
            tried += 1
            panics += r.panicked
            clean += r.code == 0
    row("foreign writer (python mcap: lz4/none/zstd, ±index)", tried, clean, panics, 0, 0)


def huge_and_endless(tmp):
    cases = [["run", "chain", "--set", "chain.grains=9223372036854775807"],
             ["run", "chain", "--set", "chain.grains=1e9"],
             ["run", "chain", "--set", "chain.grains=1e12"],
             ["run", "gas", "--set", "gas.grains=1e9"],
             ["run", "gas", "--set", "observe.bins=1e12"],
             ["run", "chain", "--set", "integrator.dt=1e-300"],
             ["run", "chain", "--set", "run.t_end=1e300"],
             ["run", "gas", "--set", "gas.length=1e-300"],
             ["run", "chain", "--set", "run.seed=18446744073709551616"]]
    fifo = os.path.join(tmp, "fifo.toml")
    os.mkfifo(fifo)
    big = os.path.join(tmp, "big.toml")
    with open(big, "w") as f:
        f.write('kind = "chain"\n' + "# padding\n" * 5_000_000)
    cases += [["run", fifo], ["run", "/dev/zero"], ["run", big], ["run", tmp]]
    tried = clean = panics = hangs = 0
    for c in cases:
        for dry in (False, True):
            args = c[:2] + ["--headless", "--no-record"] + (["--dry-run"] if dry else []) + c[2:]
            r = gl(args, timeout=20)
            tried += 1
            panics += r.panicked
            hangs += r.hung
            clean += r.code == 2 and r.err.startswith("grainline: ") and r.err.count("\n") <= 3
    row("huge sizes, endless inputs, non-files as scenes", tried, clean, panics, hangs, 0)


def signals(tmp):
    sweep_out = os.path.join(tmp, "sweep")
    rec = os.path.join(tmp, "sig.mcap")
    gl(["run", "gas", "--headless", "--set", "run.t_end=3000", "--record", rec], timeout=300)
    long_cmds = [["run", "gas", "--headless", "--json", "--set", "run.t_end=1e6", "--no-record"],
                 ["run", "chain", "--headless", "--json", "--set", "run.t_end=1e6", "--record",
                  os.path.join(tmp, "sig-run.mcap")],
                 ["sweep", "chain", "--seeds", "5000000", "--out", sweep_out],
                 ["sweep", "gas", "--seeds", "64", "--out", sweep_out + "2"],
                 ["verify", "--straight", rec],
                 ["accuracy", "chain"],
                 ["reproduce", "--out", os.path.join(tmp, "repro")]]
    tried = clean = panics = hangs = 0
    for args in long_cmds:
        for sig, want in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
            # a fresh recording path per try: --record never overwrites (exit 2)
            cmd = [a.replace("sig-run.mcap", f"sig-run-{sig.name}.mcap") for a in args]
            p = subprocess.Popen([BIN, *cmd], stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL, env={**os.environ,
                                                                 "GRAINLINE_QUIET": "1"})
            time.sleep(0.8)
            if p.poll() is not None:
                tried += 1
                print(f"    {' '.join(args[:2])}: ended (exit {p.returncode}) before the signal",
                      file=sys.stderr)
                continue  # ended before the signal: counts as not clean
            p.send_signal(sig)
            t0 = time.time()
            try:
                code = p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
                hangs += 1
                tried += 1
                continue
            took = time.time() - t0
            tried += 1
            panics += code == 101 or (code < 0 and -code != sig)
            clean += code == want and took < 1.5
            if code != want or took >= 1.5:
                print(f"    {args[0]} {sig.name}: exit {code} after {took:.2f} s", file=sys.stderr)
    row("SIGINT/SIGTERM to each long command", tried, clean, panics, hangs, 0)


def main():
    ensure_packages()
    tmp = tempfile.mkdtemp(prefix="fault-matrix-")
    n = 40 if QUICK else 220
    try:
        cases = {"writers": concurrent_writers, "names": default_name_race,
                 "overwrite": overwrite, "disk-full": disk_full,
                 "flips": lambda t: damage(t, "flip", n), "cuts": lambda t: damage(t, "cut", n),
                 "foreign": foreign, "huge": huge_and_endless, "signals": signals}
        for name, case in cases.items():
            if ONLY is None or name in ONLY:
                case(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"| case | tried | clean | panics | hangs | data lost | |")
    print("|---|---|---|---|---|---|---|")
    for r in ROWS:
        print("| " + " | ".join(str(x) for x in r) + " |")
    tot = [sum(r[i] for r in ROWS) for i in (1, 2, 3, 4, 5)]
    print(f"| total | {tot[0]} | {tot[1]} | {tot[2]} | {tot[3]} | {tot[4]} | |")
    sys.exit(0 if tot[0] == tot[1] else 1)


if __name__ == "__main__":
    main()
