"""How much of a contact's normal impulse pulls, per partner, as ε falls; and what limit_damping does.

    python -m benchmarks.studies.attraction [--eps 0.99,0.9,0.7,0.5,0.3,0.1,0.01,1e-6]

For each restitution ε of a d0 pair (t_c = 0.01 cs, the paper's side-wall factor 20), one
head-on collision per partner in the real engine (``vibrobed.collide``, dt = t_c/1000): the
measured pulling over pushing impulse (``attractive_share``) beside the closed form of the
damped oscillator (:func:`vibrobed.engines.soft.stability.attractive_share`), and the same
collision with ``clip_normal`` (limit_damping): its ε and t_c. A side-wall contact is
overdamped for ε ≤ 0.80 at factor 20 (it never rebounds): those rows give the closed form's
share of the creep only.
"""

from __future__ import annotations

import argparse
import math

from vibrobed.contact.model import ContactModel
from vibrobed.engines.soft.stability import attractive_share
from vibrobed.study.collide import collide

PARTNERS = (("grain", "pair"), ("bottom", "bottom"), ("side", "side_wall"))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--eps", default="0.99,0.9,0.8,0.7,0.5,0.3,0.1,0.01,1e-6")
    ap.add_argument("--tc", type=float, default=0.01)
    args = ap.parse_args(argv)
    print(f"t_c = {args.tc} cs, side-wall factor 20, dt = t_c/1000 (collide)")
    print(f"{'eps':>8} {'partner':>7} {'zeta':>6} {'pull/push':>10} {'closed form':>11} "
          f"{'eps clipped':>11} {'eps model':>9} {'t_c clipped':>11} {'t_c model':>9}")
    for eps in (float(e) for e in args.eps.split(",")):
        model = ContactModel(restitution=eps, contact_time=args.tc)
        clipped = ContactModel(restitution=eps, contact_time=args.tc, clip_normal=True)
        osc = model.law_spec.oscillators(model.constants(), model.wall_factor, model.side_tangential_factor, 1.0)
        for partner, where in PARTNERS:
            o = osc[where]
            zeta = o.c / (2.0 * math.sqrt(o.k))
            share = attractive_share(o.k, o.c)
            if zeta >= 1.0:
                print(f"{eps:8.3g} {partner:>7} {zeta:6.3g} {'(never rebounds)':>10} {share:11.4g}")
                continue
            a = collide(model, partner, speed=1.0)
            b = collide(clipped, partner, speed=1.0)
            print(f"{eps:8.3g} {partner:>7} {zeta:6.3g} {a['attractive_share']:10.4g} {share:11.4g} "
                  f"{b['eps']:11.4g} {a['eps_expected']:9.4g} {b['t_c']:11.4g} {a['t_c_expected']:9.4g}")


if __name__ == "__main__":
    main()
