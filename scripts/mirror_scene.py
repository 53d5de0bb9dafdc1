#!/usr/bin/python3
"""Writes a held-out variant of a scene file: mirrored left-right (y -> -y in every position and
offset, roll and yaw negated) with every dynamic object starting 3 s later, so that objects
cross other pixels at other times. Used for the interpolator's held-out live-path figures (README).
usage: mirror_scene.py IN.yaml OUT.yaml"""
import re, sys
s = open(sys.argv[1]).read()
num = r'(-?[0-9.eE+-]+)'
def vec(m):
    a, b, c = m.group(2), m.group(3), m.group(4)
    b = b[1:] if b.startswith('-') else ('-' + b if float(b) != 0 else b)
    return '%s[%s, %s, %s]' % (m.group(1), a, b, c)
s = re.sub(r'((?:position|offset): *)\[\s*' + num + r'\s*,\s*' + num + r'\s*,\s*' + num + r'\s*\]', vec, s)
def rpy(m):
    neg = lambda v: v[1:] if v.startswith('-') else ('-' + v if float(v) != 0 else v)
    return '%s[%s, %s, %s]' % (m.group(1), neg(m.group(2)), m.group(3), neg(m.group(4)))
s = re.sub(r'(rpy_deg: *)\[\s*' + num + r'\s*,\s*' + num + r'\s*,\s*' + num + r'\s*\]', rpy, s)
s = re.sub(r'(start_time: *)' + num, lambda m: '%s%g' % (m.group(1), float(m.group(2)) + 3.0), s)
s = re.sub(r'^name: *(\S+)', r'name: \1_mirrored', s, flags=re.M)
open(sys.argv[2], 'w').write(s)
