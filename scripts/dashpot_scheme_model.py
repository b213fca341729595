#!/usr/bin/env python3
"""A 1-D model of linear_dashpot's two schemes under the kernel's velocity Verlet, for the
figures in docs/physics.md ("linear_dashpot and the time step"): the largest relative error
of the rebound ratio over impact phases, per restitution e and steps per contact.

    scripts/dashpot_scheme_model.py [steps_per_contact ...]   (default: 10 15 20 30)

m* = k = 1; the head-on impact starts `phase` of a step after a step. It mirrors
dem/effects/normal/linear_dashpot.cpp (ForceLevelForce) line by line; no other physics.
"""
import math
import sys


def half_step(s, v, k, gamma, dt, m, h):
    return k * s - gamma * v if s > 0 else 0.0  # LIGGGHTS: v of half a step ago


def force_level(s, v, k, gamma, dt, m, h):
    if s <= 0:
        h.update(state=1, v=v, f=0.0)
        return 0.0
    a_other = (v - h['v']) / dt - h['f'] / m if h.get('state', 0) else 0.0
    if h.get('state') == 2:
        before, start = 0.5 * k * s * dt, h['end']
    elif v < 0:
        before, start = 0.5 * k * s * min(s / -v, dt), 0.0
    else:
        before, start = 0.5 * k * s * dt, s + 0.5 * dt * v
    c = 0.5 * gamma * dt / m
    f = ((before + 0.5 * k * s * dt) / dt + gamma * (s - start) / dt
         - 0.5 * gamma * (v + dt * a_other)) / (1 + c)
    u = v + dt * (a_other + f / m)
    end = s - 0.5 * dt * u
    if u > 0 and s - dt * u <= 0:
        f = (before + 0.5 * k * s * min(dt, s / u) - gamma * start) / dt
        end = 0.0
    h.update(state=2, v=v, f=f, end=end)
    return f


def rebound(law, e, steps_per_contact, phase):
    m = k = 1.0
    ln_e = math.log(e)
    gamma = math.sqrt(4 * m * k / (1 + (math.pi / ln_e) ** 2))
    beta = gamma / (2 * m)
    dt = math.pi / math.sqrt(k / m - beta * beta) / steps_per_contact
    gap, v, f, h, touched = dt * (3 + 1 - phase), -1.0, 0.0, {}, False
    for _ in range(20000):
        v += 0.5 * dt * f / m
        gap += dt * v
        f = law(-gap, v, k, gamma, dt, m, h)
        v += 0.5 * dt * f / m
        touched |= gap < 0
        if touched and gap > 2 * dt:
            return v
    return v  # held: the scheme made the impact stick


def main():
    counts = [float(a) for a in sys.argv[1:]] or [10, 15, 20, 30]
    for name, law in (('half_step', half_step), ('force_level', force_level)):
        for n in counts:
            errors = []
            for e in (0.01, 0.03, 0.1, 0.2, 0.3, 0.45, 0.7, 0.9):
                worst = max(abs(rebound(law, e, n, (i + 0.5) / 100) - e) for i in range(100)) / e
                errors.append('%g: %.2f %%' % (e, 100 * worst))
            print('%-11s %4g steps a contact  %s' % (name, n, ', '.join(errors)))


if __name__ == '__main__':
    main()
