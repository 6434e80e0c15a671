#!/usr/bin/env python3
"""Writes large or hostile scene files for measuring the loader (docs/errors.md, "Limits").

  tools/gen_scene.py spheres N OUT.json     N small glass spheres over a floor (600000: ~50 MB)
  tools/gen_scene.py materials N OUT.json   N materials, one shape per material (many keys)
  tools/gen_scene.py nested N OUT.json      a description nested N arrays deep

Time a load with `caustics render OUT.json --size 1 --photons 1 --gather none -q -o x.png`
(spheres, materials), or see the error (nested beyond 64).
"""
import random
import sys

HEAD = ('{\n  "camera": {"position": [0, 6, 14], "target": [0, 0, 0]},\n'
        '  "bounds": {"min": [-10, -1, -10], "max": [10, 10, 10]},\n')
LIGHT = '  "lights": [{"type": "point", "position": [0, 9, 0], "power": 100}]\n}\n'


def spheres(n, out):
    rnd = random.Random(1)
    out.write(HEAD)
    out.write('  "materials": {"floor": {"type": "diffuse"}, "glass": {"type": "glass"}},\n')
    out.write('  "shapes": [\n    {"type": "plane", "normal": [0, 1, 0], "offset": 0, '
              '"material": "floor"}')
    for _ in range(n):
        out.write(',\n    {"type": "sphere", "center": [%.3f, %.3f, %.3f], "radius": 0.01, '
                  '"material": "glass"}' % (rnd.uniform(-9.5, 9.5), rnd.uniform(0.5, 9.5),
                                            rnd.uniform(-9.5, 9.5)))
    out.write('\n  ],\n' + LIGHT)


def materials(n, out):
    out.write(HEAD + '  "materials": {\n')
    out.write(',\n'.join('    "m%d": {"type": "diffuse", "albedo": 0.5}' % i for i in range(n)))
    out.write('\n  },\n  "shapes": [\n')
    out.write(',\n'.join('    {"type": "sphere", "center": [0, 1, 0], "radius": 0.5, '
                         '"material": "m%d"}' % i for i in range(n)))
    out.write('\n  ],\n' + LIGHT)


def nested(n, out):
    out.write('{"description": ' + '[' * n + ']' * n + '}\n')


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in ('spheres', 'materials', 'nested'):
        sys.exit(__doc__)
    with open(sys.argv[3], 'w') as out:
        globals()[sys.argv[1]](int(sys.argv[2]), out)


if __name__ == '__main__':
    main()
