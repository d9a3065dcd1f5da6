"""Does the LAMMPS input of the peer harness really apply friction? One rod in two grooves.

    /usr/bin/python3 friction_check.py WORKDIR [--rodperc BUILD/bench/bench_peer_groove]

The geometry of rodperc's unit test RodInGroovesSticksAboveTheComputedThresholdAndSlidesBelow
(tests/test_dem_friction.cpp): a rod (R = 7, A = 11, n = 11, default material, cgs) with its
axis tilted by phi = 20 deg from the horizontal rests with each end constituent in the groove
between two fixed bed spheres, whose contact normals make the angle beta = 30 deg with the
axis' up-normal. Every normal is perpendicular to the axis, so the rod sticks if and only if
mu >= mu_c = tan(phi) cos(beta); once it slides, the end constituents leave the grooves.

The LAMMPS input is written the way bench_peer_lammps writes the harness's: atom_style sphere,
fix rigid/small molecule infile (mass M, inertia I_perp (1 - u u) + I_par u u), per-atom
gravity, the bed in a fix freeze group, pair gran/hooke/history Kn = k_n, Kt = 2/7 k_n,
gamma_n / M, gamma_t / M = gamma_n / (2 M), xmu = mu, dampflag 1. Runs 2 T at mu = 1.1 mu_c,
0.9 mu_c and 0 and checks what the unit test checks of rodperc (stick: |slide| < 1e-3 d_L;
0.9 mu_c: slides more than 0.02 d_L; mu = 0 slides further). With --rodperc, the same rod and
bed (WORKDIR/*/geom.txt) run in rodperc too (bench_peer_groove) and the two slides must agree
to 1e-4 d_L. Exit status 1 when a check fails.
"""
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lmpdump  # noqa: E402

# Default Material (docs/physics.md section 1), cgs.
D_L, RHO, K_N, GAMMA_N, G = 0.2, 1.0, 1e5, 0.47, 981.0
R, A, N = 7.0, 11.0, 11
PHI, BETA = math.radians(20.0), math.radians(30.0)


def rod():
    """Geometry, mass, inertia and time step of rodperc's RodGeometry (docs/physics.md 1, 2)."""
    d_S = D_L / R
    l = A * d_S
    delta = d_S * (N - A) / (N - 1)
    offsets = [(k - (N - 1) / 2) * (d_S - delta) for k in range(N)]
    M = math.pi * d_S**2 * l * RHO / 4
    I_perp = M * (l**2 / 12 + d_S**2 / 16)
    I_par = M * d_S**2 / 8
    m_L, m_S = RHO * math.pi * D_L**3 / 6, RHO * math.pi * d_S**3 / 6
    m_eff = m_L * m_S / (m_L + m_S)
    t_c = 2 * math.pi * m_eff / math.sqrt(4 * m_eff * K_N - GAMMA_N**2)
    return d_S, l, offsets, M, I_perp, I_par, t_c / 50


def write_case(d, mu):
    os.makedirs(d, exist_ok=True)
    d_S, l, offsets, M, I_perp, I_par, dt = rod()
    u = (math.cos(PHI), 0.0, math.sin(PHI))
    ep = (-math.sin(PHI), 0.0, math.cos(PHI))
    r = (5 * D_L, 5 * D_L, 5 * D_L)
    reach = 0.5 * (D_L + d_S)
    alpha0 = M * G * math.cos(PHI) / (4 * math.cos(BETA) * K_N)  # static overlap, even load
    bed = []
    for k in (0, N - 1):
        for side in (-1.0, 1.0):
            nrm = [math.cos(BETA) * ep[c] + (side * math.sin(BETA) if c == 1 else 0.0) for c in range(3)]
            bed.append([r[c] + offsets[k] * u[c] - (reach - alpha0) * nrm[c] for c in range(3)])
    m_atom = M / N
    rho_atom = m_atom / (math.pi * d_S**3 / 6)
    L = 10 * D_L
    with open(os.path.join(d, "data.lmp"), "w") as f:
        f.write(f"friction check: one rod in two grooves (cgs)\n\n{len(bed) + N} atoms\n2 atom types\n\n")
        f.write(f"0 {L!r} xlo xhi\n0 {L!r} ylo yhi\n0 {L!r} zlo zhi\n\nAtoms # sphere\n\n")
        i = 1
        for X in bed:
            f.write(f"{i} 1 {D_L!r} {RHO!r} {X[0]!r} {X[1]!r} {X[2]!r}\n")
            i += 1
        for s in offsets:
            f.write(f"{i} 2 {d_S!r} {rho_atom!r} " + " ".join(repr(r[c] + s * u[c]) for c in range(3)) + "\n")
            i += 1
        f.write("\nMolecules\n\n")
        for j in range(1, len(bed) + N + 1):
            f.write(f"{j} {0 if j <= len(bed) else 1}\n")
    with open(os.path.join(d, "geom.txt"), "w") as f:  # the same in d_L, for bench_peer_groove
        f.write("box 10 10 10\nrod " + " ".join(repr(x / D_L) for x in r) + " " + " ".join(map(repr, u)) + "\n")
        for X in bed:
            f.write("bed " + " ".join(repr(x / D_L) for x in X) + " 1\n")
    inertia = [[I_perp * ((a == b) - u[a] * u[b]) + I_par * u[a] * u[b] for b in range(3)] for a in range(3)]
    with open(os.path.join(d, "rigid.txt"), "w") as f:
        f.write("# one rod at rest\n1\n")
        f.write(f"1 {M!r} {r[0]!r} {r[1]!r} {r[2]!r} {inertia[0][0]!r} {inertia[1][1]!r} {inertia[2][2]!r} "
                f"{inertia[0][1]!r} {inertia[0][2]!r} {inertia[1][2]!r} 0 0 0 0 0 0 0 0 0\n")
    steps = round(2 * math.sqrt(D_L / G) / dt)
    skin = 0.1 * D_L
    with open(os.path.join(d, "in.lmp"), "w") as f:
        f.write(f"""units           cgs
atom_style      sphere
atom_modify     map array
boundary        p p p
newton          on
comm_modify     vel yes cutoff {0.5 * l + 0.5 * (D_L + d_S) + skin!r}
fix             prop all property/atom mol ghost yes
read_data       data.lmp fix prop NULL Molecules
group           bed type 1
group           rods type 2
pair_style      gran/hooke/history {K_N!r} {2 / 7 * K_N!r} {GAMMA_N / M!r} {0.5 * GAMMA_N / M!r} {mu!r} 1
pair_coeff      * *
neighbor        {skin!r} bin
neigh_modify    every 1 delay 0 check yes exclude type 1 1 exclude type 2 2
timestep        {dt!r}
fix             grav rods gravity {G!r} vector 0 0 -1
fix             frz bed freeze
fix             rig rods rigid/small molecule infile rigid.txt
compute         rl rods rigid/local rig mol xu yu zu
dump            d rods local {steps} dump.txt index c_rl[1] c_rl[2] c_rl[3] c_rl[4]
dump_modify     d format float %.15g
thermo_style    custom step cpu atoms
thermo          {steps}
run             {steps}
""")
    return r, u, steps


def main(work, rodperc):
    mu_c = math.tan(PHI) * math.cos(BETA)
    slides, agree = {}, []
    for name, mu in (("stick", 1.1 * mu_c), ("slide", 0.9 * mu_c), ("free", 0.0)):
        d = os.path.join(work, name)
        r, u, steps = write_case(d, mu)
        subprocess.run(["lmp", "-in", "in.lmp", "-log", "log.lammps", "-screen", "none"], cwd=d, check=True,
                       env=dict(os.environ, OMP_NUM_THREADS="1"))
        frames = lmpdump.read_dump_local(os.path.join(d, "dump.txt"))
        end = frames[max(frames)][0]
        slide = sum((end[c] - r[c]) * u[c] for c in range(3)) / D_L
        slides[name] = slide
        line = f"mu = {mu:.4f} ({mu / mu_c:.1f} mu_c): slide along u after {steps} steps (2 T): LAMMPS {slide:+.6f} d_L"
        if rodperc:
            out = subprocess.run([rodperc, "--geom", os.path.join(d, "geom.txt"), "--mu", repr(mu),
                                  "--steps", str(steps)], check=True, capture_output=True, text=True).stdout
            rp = float(out.split()[1])
            agree.append((name, abs(rp - slide) < 1e-4))
            line += f", rodperc {rp:+.6f} d_L (difference {rp - slide:+.1e})"
        print(line)
    checks = [("sticks at 1.1 mu_c (|slide| < 1e-3 d_L)", abs(slides["stick"]) < 1e-3),
              ("slides at 0.9 mu_c (slide < -0.02 d_L)", slides["slide"] < -0.02),
              ("slides further without friction", slides["free"] < slides["slide"])]
    checks += [(f"rodperc and LAMMPS agree to 1e-4 d_L ({name})", ok) for name, ok in agree]
    for what, ok in checks:
        print(f"  {'ok  ' if ok else 'FAIL'} {what}")
    print(f"mu_c = tan(phi) cos(beta) = {mu_c:.4f}; LAMMPS friction check: "
          + ("passed" if all(ok for _, ok in checks) else "FAILED"))
    return 0 if all(ok for _, ok in checks) else 1


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) not in (1, 3) or (len(args) == 3 and args[1] != "--rodperc"):
        raise SystemExit(__doc__)
    sys.exit(main(args[0], args[2] if len(args) == 3 else None))
