"""Writes reference/ross/tapered_example.toml, amb_example.toml and ross_frequencies_more.json
with ROSS 2.3.0: a conical, partly hollow shaft (Genta-Gugliotta elements) on two 1 MN/m
bearings, and the same shaft on two MagneticBearingElements with PID gains; ROSS's
Rotor.run_modal(speed, num_modes=24) at 0 and 500 rad/s, first 12 undamped wn and damped wd
(Hz) with whirl, in the format of ross_frequencies.json.

Usage: pip install ross-rotordynamics==2.3.0 "plotly<6"; python3 scripts/ross_reference.py
"""
import json
import os

import numpy as np
import ross as rs

OUT = os.path.join(os.path.dirname(__file__), "..", "reference", "ross")


def shaft():
    steel = rs.materials.steel
    ods = np.linspace(0.05, 0.09, 5).tolist() + np.linspace(0.09, 0.05, 5)[1:].tolist()
    elements = []
    for i in range(8):
        idl = 0.0 if i < 4 else 0.02
        idr = 0.0 if i < 3 else 0.02 if i >= 4 else 0.01
        elements.append(rs.ShaftElement(L=0.1, idl=idl, odl=ods[i], idr=idr, odr=ods[i + 1], material=steel, n=i))
    disks = [rs.DiskElement.from_geometry(n=3, material=steel, width=0.05, i_d=0.09, o_d=0.3)]
    return elements, disks


def amb(n, tag):
    # Schweitzer & Maslen's linearisation as ROSS does it: ks = -334 kN/m, ki = 83.6 N/A;
    # the PID gives about 1.1 MN/m and 2 kN s/m at 500 rad/s.
    return rs.MagneticBearingElement(
        n=n, g0=0.5e-3, i0=2.0, ag=4e-4, nw=150, kp_pid=16000.0, kd_pid=24.0, ki_pid=1.0e4,
        n_f=5000.0, k_amp=1.0, k_sense=1.0, tag=tag, frequency=np.logspace(0, 4, 41),
    )


def main():
    elements, disks = shaft()
    rotors = {
        "tapered_example": rs.Rotor(elements, disks, [rs.BearingElement(n=0, kxx=1e6, cxx=0), rs.BearingElement(n=8, kxx=1e6, cxx=0)]),
        "amb_example": rs.Rotor(elements, disks, [amb(0, "amb0"), amb(8, "amb1")]),
    }
    out = {}
    for name, rotor in rotors.items():
        rotor.save(os.path.join(OUT, name + ".toml"))
        modal = {}
        for speed in [0.0, 500.0]:
            m = rotor.run_modal(speed, num_modes=24)
            modal[str(speed)] = {
                "wn_hz": (m.wn[:12] / 2 / np.pi).tolist(),
                "wd_hz": (m.wd[:12] / 2 / np.pi).tolist(),
                "whirl": [str(w) for w in m.whirl_direction()[:12]],
            }
        out[name] = {"modal": modal, "file": name + ".toml"}
    description = (
        "written by scripts/ross_reference.py with ross-rotordynamics 2.3.0: Rotor.run_modal(speed, num_modes=24) "
        "at 0 and 500 rad/s, first 12 undamped wn and damped wd (Hz) with whirl"
    )
    with open(os.path.join(OUT, "ross_frequencies_more.json"), "w") as f:
        json.dump({"description": description, "rotors": out}, f, indent=1)


if __name__ == "__main__":
    main()
