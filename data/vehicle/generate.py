#!/usr/bin/env python3
"""Generates data/vehicle/x33_synthetic.toml -- the SYNTHETIC X-33-class vehicle.

Nothing here is X-33 flight data. The orders of magnitude come from public,
rounded X-33 figures (gross lift-off mass ~129 t, ~95 t of LOX/LH2, two linear
aerospike engines of ~0.91 MN sea-level / ~1.18 MN vacuum thrust each, length
~21 m, span ~23 m) and from the paper (inverse inertias of order 1e-6, ~200 s to
main-engine cutoff, a thrust reduction near 150 s, pitch below 85 deg about 15 s
after lift-off). See data/vehicle/README.md for the reasoning per quantity.

The ascent trajectory is a planar point-mass integration (thrust along the
velocity after a programmed pitch-over, exponential atmosphere, a Mach-dependent
drag coefficient) at full throttle to 150 s and 75% throttle after it, to cutoff at
tau = TAU_MECO exactly (the last row; a partial last step lands on it). Tables are
keyed by the burn progress tau = propellant used / full-throttle mass flow
(seconds of full-throttle burn), so a power-pack-out (throttle 0.5) stretches the
same tables in time: the truth model advances tau at the throttle rate.

It also writes x33_synthetic_6dof.toml: what the 6-DOF truth's forces need (mass and
propellant, thrust and Isp per engine quadrant, axial/normal/side force coefficients vs
Mach, reference area, launch site and azimuth, the cutoff velocity), derived from the same
constants, so that the 6-DOF flight can be compared with the table above. It is a separate
file so that x33_synthetic.toml -- and every rotational-truth output that fingerprints it --
is unchanged.

Run:  python3 data/vehicle/generate.py  (rewrites both TOML files; commit all three)
"""
import math
import pathlib

G0 = 9.80665
M0 = 129_000.0          # kg, gross lift-off mass
MPROP = 95_000.0        # kg, usable propellant
T_SL = 2 * 0.909e6      # N, both engines, sea level
T_VAC = 2 * 1.184e6     # N, vacuum
TAU_MECO = 187.5        # s of full-throttle burn -> MECO at 200 s with 0.75 throttle after 150 s
MDOT = MPROP / TAU_MECO  # kg/s at full throttle
S_REF = 150.0           # m^2 reference area (planform-based, rounded)
T_REDUCE = 150.0        # s, nominal throttle-down
THROTTLE_LOW = 0.75
P0 = 101_325.0


def atmosphere(h):
    rho = 1.225 * math.exp(-h / 7200.0)
    p = P0 * math.exp(-h / 7200.0)
    temp = max(216.65, 288.15 - 0.0065 * h)
    a = math.sqrt(1.4 * 287.05 * temp)
    return rho, p, a


def cd(mach):
    # zero-lift drag coefficient on S_REF: transonic drag rise, supersonic decay
    # (a blunt lifting body; CD*S ~ 12-27 m^2)
    if mach < 0.8:
        return 0.08
    if mach < 1.2:
        return 0.08 + 0.10 * (mach - 0.8) / 0.4
    return 0.18 * (1.2 / mach) ** 0.7 + 0.03


def throttle(t):
    if t < T_REDUCE:
        return 1.0
    if t < T_REDUCE + 2.0:
        return 1.0 - (1.0 - THROTTLE_LOW) * (t - T_REDUCE) / 2.0
    return THROTTLE_LOW


def pitch_program(t):
    """Programmed flight-path angle: vertical rise, pitch-over to 84.5 deg at 16 s,
    then a smooth lofted turn to ~22 deg at cutoff (the turn is steered, i.e. the
    lift needed is assumed, not modelled -- a synthetic profile)."""
    if t < 4.0:
        return math.radians(90.0)
    if t < 16.0:
        return math.radians(90.0 - 5.5 * (t - 4.0) / 12.0)
    f = min(1.0, (t - 16.0) / 184.0)
    return math.radians(84.5 - (84.5 - 22.0) * f ** 0.75)


def integrate():
    dt = 0.01
    t, tau, v, h, x, gamma = 0.0, 0.0, 0.1, 0.0, 0.0, math.radians(90.0)
    rows = []
    next_out = 0.0
    while True:
        rho, p, a = atmosphere(h)
        mach = v / a
        qbar = 0.5 * rho * v * v
        m = M0 - MDOT * tau
        thr_full = T_VAC - (T_VAC - T_SL) * p / P0
        k = throttle(t)
        thrust = k * thr_full
        at_meco = tau >= TAU_MECO - 1e-9
        if tau >= next_out - 1e-9 or at_meco:
            rows.append(dict(tau=tau, t=t, h=h, v=v, mach=mach, qbar=qbar,
                             thrust_full=thr_full, mass=m, gamma=math.degrees(gamma)))
            next_out += 2.5
        if at_meco:
            break
        # Fixed steps of dt, except the last: a partial step that ends exactly at tau_MECO, so
        # that the table's last row is the cutoff row (fixed steps advance tau by dt * k and
        # would step past tau_MECO by up to 0.0075 s at 75 % throttle, with no row there).
        step = min(dt, (TAU_MECO - tau) / k)
        drag = qbar * S_REF * cd(mach)
        vdot = (thrust - drag) / m - G0 * math.sin(gamma)
        gamma = pitch_program(t)
        v += step * vdot
        h += step * v * math.sin(gamma)
        x += step * v * math.cos(gamma)
        tau = tau + dt * k if step == dt else TAU_MECO
        t += step
    return rows


def interp(a, b, f):
    return a + (b - a) * f


def main():
    rows = integrate()
    write_rotational(rows)
    return rows


def write_rotational(rows):
    out = pathlib.Path(__file__).with_name("x33_synthetic.toml")
    L = []
    w = L.append
    w("# SYNTHETIC X-33-class vehicle -- NOT X-33 data. Generated by data/vehicle/generate.py;")
    w("# do not edit by hand. Orders of magnitude and their reasoning: data/vehicle/README.md.")
    w("# Units: SI (kg, m, s, N, N m, kg m^2, Pa); angles in degrees.")
    w("# Body axes: x forward, y right, z down; L, M, N = roll, pitch, yaw torque.")
    w("")
    w("[vehicle]")
    w('name = "synthetic X-33-class lifting body"')
    w(f"tau_meco_s = {TAU_MECO}            # seconds of full-throttle burn to main-engine cutoff")
    w(f"thrust_reduction_time_s = {T_REDUCE}  # nominal throttle-down start (unknown to the controller)")
    w("thrust_reduction_ramp_s = 2.0")
    w(f"thrust_reduction_throttle = {THROTTLE_LOW}")
    w("engine_lag_s = 0.08             # throttle response time constant")
    w("surface_lag_s = 0.04            # electromechanical actuator time constant")
    w("")
    w("# Aerodynamic moment derivatives used for wind / incidence disturbances,")
    w("# dimensional: torque = qbar * value * angle [m^3/rad]. Cm_alpha > 0: statically")
    w("# unstable in pitch, as lifting bodies are at ascent angles of attack.")
    w("[aero]")
    w("pitch_per_alpha_m3 = 180.0   # S c Cm_alpha ~ 150 m^2 * 19 m * 0.063/rad (unstable: ~1 rad/s divergence at max-q)")
    w("yaw_per_beta_m3 = -120.0     # S b Cn_beta < 0: directionally unstable (N = qbar*k*beta)")
    w("roll_per_beta_m3 = -50.0     # S b Cl_beta < 0: dihedral effect")
    w("")
    w("# thrust_z_offset_m (trajectory column): how far the thrust line passes below the")
    w("# CG (the CG rises as the tanks drain); pitch torque = thrust * offset (nose up).")
    w("# The integrator trims it; the throttle-down near 150 s changes it abruptly.")
    w("")
    w("# Ascent trajectory table vs burn progress tau (s of full-throttle burn).")
    w("# t_nominal_s: nominal flight time at that tau. Mass properties, thrust at full")
    w("# throttle (sea-level -> vacuum), altitude, relative velocity, Mach, qbar.")
    w("[trajectory]")
    cols = ["tau_s", "t_nominal_s", "altitude_m", "velocity_m_s", "mach", "qbar_pa", "thrust_full_n",
            "mass_kg", "ixx", "iyy", "izz", "ixz", "thrust_z_offset_m"]
    w("columns = [" + ", ".join(f'"{c}"' for c in cols) + "]")
    w("rows = [")
    for r in rows:
        f = r["tau"] / TAU_MECO  # propellant fraction used
        # inertias: tanks drain; nonlinear because the LH2/LOX tanks sit fore/aft of the CG
        g = f ** 0.9
        ixx = interp(1.6e6, 0.8e6, g)
        iyy = interp(4.0e6, 2.0e6, g)
        izz = interp(4.6e6, 2.4e6, g)
        ixz = interp(1.0e5, 0.5e5, g)
        zoff = interp(0.00, 0.15, f)   # CG rises relative to the thrust line
        vals = [r["tau"], r["t"], r["h"], r["v"], r["mach"], r["qbar"], r["thrust_full"], r["mass"],
                ixx, iyy, izz, ixz, zoff]
        w("  [" + ", ".join(f"{v:.6g}" for v in vals) + "],")
    w("]")
    w("")
    w("# Guidance: commanded Euler angles (3-2-1: yaw psi, pitch theta, roll phi) vs")
    w("# relative velocity. theta follows the point-mass flight-path angle (zero angle")
    w("# of attack); a small yaw steering and roll program exercise the lateral axes.")
    w("[guidance]")
    w('columns = ["velocity_m_s", "roll_deg", "pitch_deg", "yaw_deg"]')
    w("rows = [")
    last_v = -1.0
    for r in rows:
        if r["v"] <= last_v + 1e-6:
            continue
        last_v = r["v"]
        v = r["v"]
        roll = 0.0 if v < 300 else min(4.0, 4.0 * (v - 300) / 900)
        yaw = 0.0 if v < 600 else min(3.0, 3.0 * (v - 600) / 1200)
        w(f"  [{v:.6g}, {roll:.4g}, {r['gamma']:.6g}, {yaw:.4g}],")
    w("]")
    w("")
    w("# Effectors. Aerosurfaces: torque = qbar * moment_m3 * deflection(rad);")
    w("# positive deflection = trailing edge down (flaps, elevons) / trailing edge left")
    w("# (rudders). Engine quadrants: differential throttle d (fraction of the quadrant's")
    w("# thrust); torque = d * (thrust/4) * (r x direction), r from the CG [m].")
    eff = [
        # name, kind, min, max, rate(deg/s or 1/s), moment or (r, dir)
        ("right_flap", "surface", -15.0, 25.0, 40.0, (-3.0, -19.0, 0.0)),
        ("left_flap", "surface", -15.0, 25.0, 40.0, (3.0, -19.0, 0.0)),
        ("right_inboard_elevon", "surface", -30.0, 30.0, 50.0, (-10.0, -12.0, 0.0)),
        ("left_inboard_elevon", "surface", -30.0, 30.0, 50.0, (10.0, -12.0, 0.0)),
        ("right_outboard_elevon", "surface", -30.0, 30.0, 50.0, (-16.0, -8.0, 0.0)),
        ("left_outboard_elevon", "surface", -30.0, 30.0, 50.0, (16.0, -8.0, 0.0)),
        ("right_rudder", "surface", -30.0, 30.0, 50.0, (3.0, 2.0, -15.0)),
        ("left_rudder", "surface", -30.0, 30.0, 50.0, (3.0, -2.0, -15.0)),
    ]
    cant = math.radians(15.0)
    eng = [
        ("engine_upper_right", (-10.0, 2.5, -1.0), (math.cos(cant), 0.0, -math.sin(cant))),
        ("engine_upper_left", (-10.0, -2.5, -1.0), (math.cos(cant), 0.0, -math.sin(cant))),
        ("engine_lower_right", (-10.0, 2.5, 1.0), (math.cos(cant), 0.0, math.sin(cant))),
        ("engine_lower_left", (-10.0, -2.5, 1.0), (math.cos(cant), 0.0, math.sin(cant))),
    ]
    for name, kind, lo, hi, rate, mom in eff:
        w("")
        w("[[effector]]")
        w(f'name = "{name}"')
        w(f'kind = "{kind}"')
        w(f"min_deg = {lo}")
        w(f"max_deg = {hi}")
        w(f"rate_deg_s = {rate}")
        w(f"moment_m3 = [{mom[0]}, {mom[1]}, {mom[2]}]")
    for name, r, d in eng:
        w("")
        w("[[effector]]")
        w(f'name = "{name}"')
        w('kind = "engine"')
        w("min = -0.15              # differential throttle, fraction of quadrant thrust")
        w("max = 0.15")
        w("rate_per_s = 0.6")
        w(f"position_m = [{r[0]}, {r[1]}, {r[2]}]")
        w(f"direction = [{d[0]:.6f}, {d[1]:.6f}, {d[2]:.6f}]")
    out.write_text("\n".join(L) + "\n")
    meco = rows[-1]
    qmax = max(rows, key=lambda r: r["qbar"])
    print(f"wrote {out}: {len(rows)} rows; MECO t={meco['t']:.1f}s v={meco['v']:.0f} h={meco['h']:.0f} "
          f"gamma={meco['gamma']:.1f}; max-q {qmax['qbar']:.0f} Pa at t={qmax['t']:.1f}s M={qmax['mach']:.2f}")
    for r in rows:
        if abs(r["t"] - 15) < 1.3:
            print(f"  t={r['t']:.1f} gamma={r['gamma']:.2f}")


# ---------------------------------------------------------------------------------------
# 6-DOF data (x33_synthetic_6dof.toml); reasoning per quantity in data/vehicle/README.md
# ---------------------------------------------------------------------------------------
# Launch site: the X-33 was to fly from its launch complex at Edwards AFB, California, to
# Michael Army Airfield, Dugway Proving Ground, Utah. Coordinates rounded to 0.1 deg; the
# launch azimuth is the initial great-circle bearing between them. Elevation neglected
# (altitude 0), as the table's atmosphere starts at sea level.
SITE = (34.9, -117.9)      # Edwards AFB (deg N, deg E)
LANDING = (40.2, -112.9)   # Michael AAF, Dugway (deg N, deg E)
# Propellant: the table burns all 95 t to cutoff; the 6-DOF vehicle carries a 1 % flight-
# performance reserve on top, so that the nominal cuts off on velocity with the reserve left
# and a slower flight (a power-pack-out) can burn longer before depletion.
RESERVE = 0.01
# Cutoff: the inertial speed at which the nominal 6-DOF flight (S01, theta-D, seed 1) has
# burned the table's 95 t (tau = tau_MECO), measured with the 6-DOF truth; see README.
CUTOFF_V_INERTIAL = 4355.0


def bearing_deg(a, b):
    p1, l1 = map(math.radians, a)
    p2, l2 = map(math.radians, b)
    dl = l2 - l1
    return math.degrees(math.atan2(math.sin(dl) * math.cos(p2),
                                   math.cos(p1) * math.sin(p2) - math.sin(p1) * math.cos(p2) * math.cos(dl)))


def cn_alpha(mach):
    """Normal-force slope per rad on S_REF. Subsonic: Helmbold's low-aspect-ratio lift slope
    2 pi A / (2 + sqrt(4 + A^2)) for an effective A = 1.5 (a lifting body's lifting planform),
    Prandtl-Glauert 1/sqrt(1 - M^2) to M = 0.8; supersonic from M = 1.2: Ackeret's
    4/sqrt(M^2 - 1) times the same low-aspect-ratio factor (A/(A + 2)), with a floor of 0.6;
    linear in between."""
    a = 1.5
    sub = 2 * math.pi * a / (2 + math.sqrt(4 + a * a))

    def supersonic(m):
        return max(0.6, 4.0 / math.sqrt(m * m - 1.0) * a / (a + 2.0))
    if mach <= 0.8:
        return sub / math.sqrt(1 - mach * mach)
    if mach < 1.2:
        lo, hi = sub / math.sqrt(1 - 0.64), supersonic(1.2)
        return lo + (hi - lo) * (mach - 0.8) / 0.4
    return supersonic(mach)


def write_six_dof(rows):
    out = pathlib.Path(__file__).with_name("x33_synthetic_6dof.toml")
    az = bearing_deg(SITE, LANDING)
    isp_vac = T_VAC / (MDOT * G0)
    L = []
    w = L.append
    w("# SYNTHETIC X-33-class vehicle, 6-DOF truth data -- NOT X-33 data. Generated by")
    w("# data/vehicle/generate.py; do not edit by hand. Reasoning: data/vehicle/README.md.")
    w("# Used with x33_synthetic.toml (same stem + _6dof) when [simulation] truth = \"six_dof\".")
    w("# Units: SI; angles in degrees; coefficients per radian on reference_area_m2.")
    w("")
    w("[six_dof]")
    w(f"gross_mass_kg = {M0:.1f}            # = the table's mass at tau = 0")
    w(f"propellant_kg = {MPROP * (1 + RESERVE):.1f}        # 95 t to the table's cutoff + {RESERVE:.0%} reserve")
    w(f"cutoff_inertial_velocity_m_s = {CUTOFF_V_INERTIAL:.1f}  # nominal 6-DOF inertial speed at tau = tau_MECO (measured)")
    w("")
    w("[six_dof.launch]")
    w(f"latitude_deg = {SITE[0]}       # Edwards AFB, California (rounded)")
    w(f"longitude_deg = {SITE[1]}")
    w(f"azimuth_deg = {az:.2f}        # initial great-circle bearing to Michael AAF, Utah ({LANDING[0]} N, {LANDING[1]} E)")
    w("altitude_m = 0.0              # elevation neglected, as in the table")
    w("")
    w("# Per engine quadrant (four alike; two linear aerospikes = four quadrants).")
    w("[six_dof.engine]")
    w(f"thrust_vac_n = {T_VAC / 4:.1f}")
    w(f"thrust_sl_n = {T_SL / 4:.1f}")
    w(f"isp_vac_s = {isp_vac:.3f}          # = T_vac / (mdot g0) with the table's mass flow {MDOT:.3f} kg/s")
    w("")
    # the moments' reference Mach: the trajectory table's at its max-q row, the design point
    # where the constant [aero] derivatives of the rotational model matter most
    m_ref = max(rows, key=lambda r: r["qbar"])["mach"]
    w("# Force coefficients vs Mach on reference_area_m2: C_A axial (the table's drag")
    w("# coefficient, with its step at Mach 1.2 kept within 0.01 Mach), C_N = cn_alpha_per_rad *")
    w("# alpha, C_Y = cy_beta_per_rad * beta.")
    w("[six_dof.aero]")
    w(f"reference_area_m2 = {S_REF}")
    w("# Moments: C_N and C_Y act at fixed centres of pressure whose arms make the moments equal")
    w("# the vehicle file's [aero] derivatives at this Mach (the table's max-q Mach).")
    w(f"moment_reference_mach = {m_ref:.3f}")
    w('columns = ["mach", "ca", "cn_alpha_per_rad", "cy_beta_per_rad"]')
    w("rows = [")
    machs = [0.0, 0.4, 0.6, 0.8, 0.9, 1.0, 1.1, 1.19, 1.2, 1.4, 1.6, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 15.0, 20.0]
    for m in machs:
        cn = cn_alpha(m)
        w(f"  [{m}, {cd(m):.6g}, {cn:.6g}, {-0.4 * cn:.6g}],")
    w("]")
    out.write_text("\n".join(L) + "\n")
    print(f"wrote {out}: azimuth {az:.2f} deg, Isp_vac {isp_vac:.1f} s, Isp_sl {T_SL / (MDOT * G0):.1f} s")


if __name__ == "__main__":
    write_six_dof(main())
