"""The strip footing on H-model sand (Table 2) in Kratos GeoMechanics, in one command:

    python examples/kratos/run_footing.py                # the UMAT decks (footing_umat/)
    python examples/kratos/run_footing.py --udsm         # the PLAXIS-format UDSM decks
    python examples/kratos/run_footing.py --profile      # and the UMAT's share of run time

It runs the decks of this folder (a K0 stage, then the footing pushed down 0.12 m) in a copy
under examples/kratos/out/, links the hmicro library the decks name (./libhmicro_kratos.so or
./libhmicro_umat.so) into the copy, and writes the load-settlement curve (CSV), the figure
(PNG: the curve, the deformed mesh with the mobilised-friction field) and the summary (JSON):
the limit load beside the classical bearing capacity with the model's own peak friction
angle. `hmicro kratos footing` does the same from freshly written decks. The decks were
written by `hmicro kratos decks --interface umat --output examples/kratos/footing_umat` (and
udsm); docs/hosts/kratos.md explains them.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from hmicro.fe import kratos as K

HERE = Path(__file__).resolve().parent


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--udsm", action="store_true", help="the UDSM decks (footing_udsm/)")
    ap.add_argument("--profile", action="store_true", help="time the UMAT calls (needs gcc)")
    ap.add_argument("--output", default=str(HERE / "out"), help="where the copy and results go")
    args = ap.parse_args()
    reason = K.available()
    if reason:
        print(f"run_footing: {reason}", file=sys.stderr)
        return 1
    iface = "udsm" if args.udsm else "umat"
    try:
        s = K.run_footing(args.output, decks=HERE / f"footing_{iface}", profile=args.profile)
    except K.KratosError as exc:
        print(f"run_footing: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 1
    c = s["classical"]
    print(f"{s['elements']} elements, {s['steps']} steps, {s['iterations']} iterations, "
          f"{s['wall']:.1f} s")
    print(f"limit load {s['q_peak']/1e3:.0f} kPa at s/B = {100*s['s_peak']/s['B']:.2f} %, "
          f"{s['q_end']/1e3:.0f} kPa at s/B = {100*s['s_end']/s['B']:.1f} %")
    print(f"classical, phi_peak = {s['phi_peak']:.1f} deg (biaxial at {s['p_ref']/1e3:.1f} kPa): "
          f"N_q = {c['Nq']:.1f}, {c['q_hansen']/1e3:.0f} kPa with Brinch Hansen's "
          f"N_gamma = {c['Ngamma_hansen']:.1f}, {c['q_vesic']/1e3:.0f} kPa with Vesic's "
          f"N_gamma = {c['Ngamma_vesic']:.1f}")
    if args.profile:
        print(f"UMAT: {s['umat_calls']} calls, {s['umat_seconds']:.2f} s = "
              f"{100*s['umat_share_of_stages']:.0f} % of the Kratos stages "
              f"({100*s['umat_share_of_run']:.0f} % of the whole run)")
    print(Path(args.output) / f"footing_{iface}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
