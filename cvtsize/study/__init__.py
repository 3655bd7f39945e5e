"""Design studies over many designs.

batch      the static stages (kinematics … hydraulics) over N designs at once: a base spec and
           override arrays by dotted path → per check id value/limit/passed[N], the headline
           results per design, the designs that break a spec rule (``evaluate``)
paths      dotted spec paths: parsed, resolved on the base spec, applied as arrays
validity   the spec's rules (field ranges, cross-field rules) over a batch of designs
"""
