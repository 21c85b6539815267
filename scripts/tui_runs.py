#!/usr/bin/env python3
"""One `grainline run` with the TUI attached in a tmux pane of 80x24, or the same run headless,
and what it reports: steps (events), the controller's wall time, the summary's `phases`.

A TUI run goes at pace max (`--pace max`, the `m` key); when its screen says `■ finished`
it is quit with `q`, and the run's `--json` object is read from the file named by
GRAINLINE_SUMMARY_JSON (the TUI itself prints a person's summary). Both sides report the simulation thread's own clock
(`wall_s`: from the controller's start to its end), so start-up and drawing after the end
are not in either. Shared by bench-tui.sh and scaling.sh.
"""
import json, os, subprocess, tempfile, time


def sh(*argv):
    return subprocess.run(argv, capture_output=True, text=True).stdout


def threads(pid):
    """CPU seconds of each thread of `pid` by name (user + sys)."""
    out = {}
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            try:
                comm = open(f"/proc/{pid}/task/{task}/comm").read().strip()
                f = open(f"/proc/{pid}/task/{task}/stat").read().rsplit(")", 1)[1].split()
                out[comm] = out.get(comm, 0.0) + (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")
            except OSError:
                pass
    except OSError:
        pass
    return out


def result(steps, wall, phases, extra=None):
    r = {"steps": steps, "wall_s": wall, "rate": steps / wall if wall > 0 else 0.0,
         "phases": phases}
    r.update(extra or {})
    return r


def headless(binary, scene, sets, record=None, session=None, timeout=1800):
    """The run headless, in a fresh tmux session too: the TUI's runs go in one, and a
    session is a scheduling group of its own (autogroup), so on a loaded machine a run
    started from this script's shell would compete differently."""
    session = session or f"grainline-headless-{os.getpid()}"
    out = f"/tmp/grainline-headless-{os.getpid()}.json"
    argv = [binary, "run", scene, "--headless", "--json"]
    for s in sets:
        argv += ["--set", s]
    argv += ["--record", record, "--force"] if record else ["--no-record"]
    line = ("GRAINLINE_QUIET=1 " + " ".join(f"'{c}'" for c in argv)
            + f" >'{out}' 2>'{out}.err'; echo EXIT=$?; sleep 600")
    sh("tmux", "kill-session", "-t", session)
    subprocess.run(["tmux", "new-session", "-d", "-s", session, "-x", "80", "-y", "24", line],
                   check=True)
    try:
        start, screen, pid, cpu = time.monotonic(), "", None, {}
        while time.monotonic() - start < timeout:
            screen = sh("tmux", "capture-pane", "-p", "-t", session)
            if "EXIT=" in screen:
                break
            if pid is None:
                pane = sh("tmux", "display", "-p", "-t", session, "#{pane_pid}").strip()
                kids = sh("pgrep", "-P", pane, "-x", "grainline").split() if pane else []
                pid = int(kids[0]) if kids else None
            if pid:
                now = threads(pid)
                if "simulation" in now:
                    cpu = now
            time.sleep(0.1)
        if "EXIT=0" not in screen:
            err = open(f"{out}.err").read()[-500:] if os.path.exists(f"{out}.err") else ""
            raise SystemExit(f"FAIL: {' '.join(argv)}: {screen.strip()[-200:]} {err}")
        d = json.load(open(out))
    finally:
        sh("tmux", "kill-session", "-t", session)
        for f in (out, f"{out}.err"):
            if os.path.exists(f):
                os.remove(f)
    steps = d.get("events", d.get("steps"))
    sim = cpu.get("simulation", 0.0)
    return result(steps, d["wall_s"], d.get("phases"),
                  {"summary": d, "sim_cpu_s": sim, "cpu_rate": steps / sim if sim else None})


def tui(binary, scene, sets, record=None, session=None, fps_probe=0.0, timeout=1800):
    """The run in a fresh 80x24 tmux session. `fps_probe` > 0: for that many seconds in the
    middle of the run, poll the pane at 20 Hz and count how often the screen changed."""
    session = session or f"grainline-tui-{os.getpid()}"
    cmd = [binary, "run", scene, "--pace", "max"]
    for s in sets:
        cmd += ["--set", s]
    cmd += ["--record", record, "--force"] if record else ["--no-record"]
    # The TUI prints a person's summary when it quits; the `--json` object goes to a file.
    summary_file = os.path.join(tempfile.gettempdir(), f"{session}-summary.json")
    if os.path.exists(summary_file):
        os.remove(summary_file)
    line = (f"GRAINLINE_SUMMARY_JSON='{summary_file}' " + " ".join(f"'{c}'" for c in cmd)
            + "; echo EXIT=$?; sleep 600")
    sh("tmux", "kill-session", "-t", session)
    subprocess.run(["tmux", "new-session", "-d", "-s", session, "-x", "80", "-y", "24", line],
                   check=True)
    try:
        pid = None
        for _ in range(200):
            pane = sh("tmux", "display", "-p", "-t", session, "#{pane_pid}").strip()
            kids = sh("pgrep", "-P", pane, "-x", "grainline").split()
            if kids:
                pid = int(kids[0])
                break
            time.sleep(0.05)
        cpu, changes, probed = {}, 0, 0.0
        start = time.monotonic()
        while time.monotonic() - start < timeout:
            screen = sh("tmux", "capture-pane", "-p", "-t", session)
            if pid:
                now = threads(pid)
                if "simulation" in now:
                    cpu = now
            if "■ finished" in screen or "EXIT=" in screen or "■ stopped" in screen:
                break
            if fps_probe > 0 and probed == 0.0 and time.monotonic() - start > 2.0:
                t0, last = time.monotonic(), screen
                while time.monotonic() - t0 < fps_probe:
                    s = sh("tmux", "capture-pane", "-p", "-t", session)
                    if s != last:
                        changes, last = changes + 1, s
                    time.sleep(0.05)
                probed = time.monotonic() - t0
                continue
            time.sleep(0.5)
        if "■ finished" not in screen:
            raise SystemExit(f"FAIL: the TUI run did not finish:\n{screen}")
        text = ""
        for k in range(600):
            if k % 20 == 0:  # a key can be lost while the screen is redrawn: ask again
                sh("tmux", "send-keys", "-t", session, "q")
            time.sleep(0.1)
            text = sh("tmux", "capture-pane", "-p", "-J", "-S", "-400", "-t", session)
            if "EXIT=" in text:
                break
        try:
            with open(summary_file) as f:
                d = json.load(f)
        except (OSError, ValueError):
            raise SystemExit(f"FAIL: no summary after the TUI quit:\n{text[-3000:]}")
        os.remove(summary_file)
        steps = float(d.get("events", d.get("steps", 0)))
        ui, sim = cpu.get("grainline", 0.0), cpu.get("simulation", 0.0)
        return result(steps, float(d["wall_s"]), d.get("phases"), {
            "sim_cpu_s": sim, "cpu_rate": steps / sim if sim else None,
            "ui_over_sim_cpu": ui / sim if sim > 0 else float("nan"),
            "screen_changes_per_s": changes / probed if probed > 0 else None,
            "summary": {"active": d["active"]} if "active" in d else {},
        })
    finally:
        sh("tmux", "kill-session", "-t", session)
