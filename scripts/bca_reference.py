#!/usr/bin/env python3
"""bca_reference.py -- independent high-precision reference values for the binary collision
approximation (BCA) of grainline (src/physics/bca.rs, tests/bca_reference.rs).

Residence time of the pulse on one grain (PHYSICS.md section 2), v0 = 1:

    R(z) = 1 + (8/5)(d^(5/2) - z^(5/2)) + (4B/7)(d^7 - z^7) + 4 f (z - d),
    t    = int_d^{z_m} dz / sqrt(R(z)),   R(z_m) = 0,   speed = 1/t.

Independence from the Rust code: mpmath at 60 digits, the radicand written naively (no
cancellation-free rewriting), z_m from mpmath.findroot on a doubling bracket, and the integral
computed TWICE by unrelated rules -- (A) tanh-sinh on dz/sqrt(R) directly (it tolerates the
endpoint singularity), (B) Gauss-Legendre after z = z_m - s^2 on the upper half and z = u^2 on
the lower half.  A and B must agree to 1e-30 or the script fails.  Gravity: d_k solves
F(d_k) = k g (the double k*g, exactly as the Rust code forms it), f = k g.

Usage:
    python3 scripts/bca_reference.py            # table, 30 digits, A-vs-B agreement
    python3 scripts/bca_reference.py --rust     # the same values as Rust literals
    python3 scripts/bca_reference.py --write-test   # regenerate tests/bca_reference.rs tables
Needs mpmath (pip install mpmath).
"""
import sys

try:
    import mpmath as mp
except ImportError:  # pragma: no cover
    sys.exit("bca_reference.py needs mpmath: pip install mpmath")

mp.mp.dps = 60

# (B, delta, f) where f=None means f = F(delta) (precompression / sonic)
RESIDENCE_CASES = [
    (0.0, 0.0, None), (1e-5, 0.0, None), (1.0, 0.0, None), (4.0, 0.0, None),
    (20.0, 0.0, None), (1e30, 0.0, None),
    (1e-5, 1e-3, None), (1e-5, 0.05, None), (1e-5, 0.2, None), (1e-5, 1.0, None),
    (4.0, 0.05, None), (4.0, 0.2, None), (20.0, 0.2, None), (0.0, 0.13, None),
    (1e-5, 10.0, None),
    # a load different from F(delta): R rises first, then falls (bracket from z*)
    (4.0, 0.1, "2F"), (1e-5, 0.0, 0.3),
]
# (B, g, k): grain k of a gravity column, load k*g
GRAVITY_CASES = [
    (1e-5, 1e-3, 1), (1e-5, 1e-3, 50), (1e-5, 1e-3, 100), (1e-5, 1e-2, 1000),
    (4.0, 1e-2, 1000), (20.0, 1e-2, 500),
]
# (B, g, K): arrival time at grain K = sum_{k<K} t_k
ARRIVAL_CASES = [(1e-5, 1e-3, 20), (4.0, 1e-2, 10)]


def force(B, d):
    return d ** mp.mpf(1.5) + B * d ** 6 if d > 0 else mp.mpf(0)


def static_overlap(B, load):
    load = mp.mpf(load)
    if load == 0:
        return mp.mpf(0)
    lo, hi = mp.mpf(0), load ** (mp.mpf(2) / 3)  # F(hi) >= hi^(3/2) = load
    for _ in range(mp.mp.prec // 2):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if force(B, mid) < load else (lo, mid)
    return mp.findroot(lambda d: force(B, d) - load, (lo + hi) / 2, solver="newton")


def collision(B, delta, f, check=True):
    """(t by tanh-sinh, t by substituted Gauss-Legendre or None if not check, z_m)."""
    B, d, f = mp.mpf(B), mp.mpf(delta), mp.mpf(f)

    def R(z):
        return (1 + mp.mpf(8) / 5 * (d ** mp.mpf(2.5) - z ** mp.mpf(2.5))
                + 4 * B / 7 * (d ** 7 - z ** 7) + 4 * f * (z - d))

    # bracket: R(d) = 1; step right until negative
    lo, step = d, mp.mpf("1e-6")
    while R(lo + step) >= 0:
        lo, step = lo + step, step * 2
    hi = lo + step
    for _ in range(mp.mp.prec // 2):  # plain bisection to half the digits, then Newton
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if R(mid) >= 0 else (lo, mid)
    zm = mp.findroot(R, (lo + hi) / 2, solver="newton")
    assert lo - (hi - lo) <= zm <= hi + (hi - lo), "Newton left the bisection bracket"
    dR = -4 * (force(B, zm) - f)
    zh = (d + zm) / 2

    def integrand_a(z):
        val = R(z)
        if z > zh and val <= 0:  # rounding within 1e-55 of z_m: use the local form
            val = -dR * (zm - z)
        return 1 / mp.sqrt(val)

    ta = mp.quad(integrand_a, [d, zh, zm], method="tanh-sinh")
    if not check:
        return ta, None, zm
    # B: lower half z = u^2 (analytic in u even for d = 0), upper half z = zm - s^2
    lower = mp.quad(lambda u: 2 * u / mp.sqrt(R(u * u)), [mp.sqrt(d), mp.sqrt(zh)],
                    method="gauss-legendre")
    s_hi = mp.sqrt(zm - zh)
    upper = mp.quad(lambda s: 2 * s / mp.sqrt(R(zm - s * s)) if s > 0 else 2 / mp.sqrt(-dR),
                    [0, s_hi / 2, s_hi], method="gauss-legendre")
    tb = lower + upper
    return ta, tb, zm


def run():
    rows = []
    worst = mp.mpf(0)
    for (B, delta, f) in RESIDENCE_CASES:
        if f is None:
            fv = force(B, mp.mpf(delta))
        elif f == "2F":
            fv = 2 * force(B, mp.mpf(delta))
        else:
            fv = mp.mpf(f)
        ta, tb, zm = collision(B, delta, fv)
        worst = max(worst, abs(ta - tb) / ta)
        rows.append(dict(kind="residence", b=B, delta=delta, f=f, time=ta, z_max=zm))
    for (B, g, k) in GRAVITY_CASES:
        load = k * g  # IEEE double product, as in Rust
        dk = static_overlap(B, load)
        ta, tb, zm = collision(B, dk, mp.mpf(load))
        worst = max(worst, abs(ta - tb) / ta)
        rows.append(dict(kind="gravity", b=B, g=g, k=k, delta=dk, time=ta, z_max=zm))
    for (B, g, K) in ARRIVAL_CASES:
        total = mp.mpf(0)
        for k in range(1, K):
            load = k * g
            dk = static_overlap(B, load)
            ta, tb, _ = collision(B, dk, mp.mpf(load))
            worst = max(worst, abs(ta - tb) / ta)
            total += ta
        rows.append(dict(kind="arrival", b=B, g=g, k=K, time=total))
    return rows, worst


def closed_forms():
    beta = mp.beta(mp.mpf(2) / 5, mp.mpf(1) / 2)
    zm = (mp.mpf(5) / 8) ** (mp.mpf(2) / 5)
    t32 = zm * mp.mpf(2) / 5 * beta
    c7 = (mp.mpf(7) / 4) ** (mp.mpf(1) / 7) * mp.beta(mp.mpf(1) / 7, mp.mpf(1) / 2) / 7
    return beta, zm, t32, c7


def rust_tables(lines):
    """The generated block of tests/bca_reference.rs from the --rust lines."""
    out = [l for l in lines if l.startswith("//")]
    for kind, name in (("R", "RESIDENCES"), ("G", "GRAVITY"), ("A", "ARRIVALS")):
        out.append("const %s: &[%s] = &[" % (name, kind))
        out += [l for l in lines if l.startswith("    %s {" % kind)]
        out.append("];")
    return out


def write_test(lines):
    import os
    import subprocess
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests",
                        "bca_reference.rs")
    text = open(path).read()
    begin, end = "// BEGIN GENERATED", "// END GENERATED"
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    block = "\n".join([begin + " (python3 scripts/bca_reference.py --write-test)"]
                      + rust_tables(lines) + [end])
    open(path, "w").write(head + block + tail)
    subprocess.run(["rustfmt", "--edition", "2024", path], check=False)
    print("rewrote", os.path.normpath(path))


def main():
    rust = "--rust" in sys.argv or "--write-test" in sys.argv
    rows, worst = run()
    beta, zm, t32, c7 = closed_forms()
    n30 = lambda x: mp.nstr(x, 30)
    n17 = lambda x: repr(float(x))  # nearest double, shortest round-trip digits
    if rust:
        lines = []
        emit = lines.append
        emit("// generated by: python3 scripts/bca_reference.py --rust  (mpmath %s, dps %d)"
              % (mp.__version__, mp.mp.dps))
        emit("// Beta(2/5,1/2) = %s" % n30(beta))
        emit("// pure 3/2 law: z_m = %s, t = %s" % (n30(zm), n30(t32)))
        emit("// pure 6 law: t * B^(1/7) -> %s" % n30(c7))
        for r in rows:
            if r["kind"] == "residence":
                f = {None: "Load::Static", "2F": "Load::TwiceStatic"}.get(
                    r["f"], "Load::Given(%r)" % r["f"])
                emit("    R { b: %r, delta: %r, load: %s, time: %s, z_max: %s }, // %s"
                      % (r["b"], r["delta"], f, n17(r["time"]), n17(r["z_max"]), n30(r["time"])))
            elif r["kind"] == "gravity":
                emit("    G { b: %r, g: %r, k: %d, delta: %s, time: %s, z_max: %s }, // %s"
                      % (r["b"], r["g"], r["k"], n17(r["delta"]), n17(r["time"]),
                         n17(r["z_max"]), n30(r["time"])))
            else:
                emit("    A { b: %r, g: %r, k: %d, arrival: %s }, // %s"
                      % (r["b"], r["g"], r["k"], n17(r["time"]), n30(r["time"])))
        if "--write-test" in sys.argv:
            write_test(lines)
        else:
            for l in lines:
                print(l)
    else:
        print("mpmath %s, dps %d; tanh-sinh vs Gauss-Legendre(substituted) max rel diff %s"
              % (mp.__version__, mp.mp.dps, mp.nstr(worst, 3)))
        print("Beta(2/5,1/2) = %s" % n30(beta))
        print("B=0, delta=0: z_m = (5/8)^(2/5) = %s, t = z_m (2/5) Beta = %s"
              % (n30(zm), n30(t32)))
        print("pure 6-power limit: t B^(1/7) -> (7/4)^(1/7) Beta(1/7,1/2)/7 = %s" % n30(c7))
        for r in rows:
            if r["kind"] == "residence":
                print("residence B=%-6g delta=%-6g f=%-6s  t=%s  z_m=%s  speed=%s"
                      % (r["b"], r["delta"], r["f"] or "F(d)", n30(r["time"]),
                         mp.nstr(r["z_max"], 20), mp.nstr(1 / r["time"], 20)))
            elif r["kind"] == "gravity":
                print("gravity   B=%-6g g=%-6g k=%-5d delta_k=%s  t_k=%s"
                      % (r["b"], r["g"], r["k"], mp.nstr(r["delta"], 20), n30(r["time"])))
            else:
                print("arrival   B=%-6g g=%-6g at grain %d: %s"
                      % (r["b"], r["g"], r["k"], n30(r["time"])))
    if worst > mp.mpf("1e-30"):
        sys.exit("reference methods disagree: %s" % mp.nstr(worst, 3))


if __name__ == "__main__":
    main()
