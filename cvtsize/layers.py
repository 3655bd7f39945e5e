"""The layer table: every top-level module or package of cvtsize, bottom first.

A unit may import only units *below* it (and its own modules); nothing imports upwards,
nothing forms a cycle, and no module uses another module's private (``_name``) names.
tests/test_code_shape.py checks every import of the package against this table, lazy
imports inside functions included, and docs/architecture.md's layer table against it.

This module is data only: it imports nothing.
"""

#: (unit, what it holds), bottom first; a unit is a top-level module or package of cvtsize
LAYERS = (
    ("__init__", "the version"),
    ("layers", "this table"),
    ("records", "dataclasses whose generated methods are compiled when first used (the "
                "standard library's fields, params and behaviour)"),
    ("machine", "what this process may use of the machine (its cores)"),
    ("unit_grammar", "the unit expressions a spec may write (pint lazily, for names "
                     "outside its table)"),
    ("units", "the only place that knows display units: parsing spec quantities, "
              "converting and formatting results"),
    ("defaults", "named numerical defaults, read by the spec rules and the stages and shown "
                 "in the assumptions table"),
    ("section", "spec sections: frozen records validated from their annotations (pydantic "
                "only as the twin that words a bad spec's errors and writes the schema)"),
    ("fields", "spec field building blocks: quantity fields with units and ranges, the "
               "strict section base"),
    ("results", "Check, StageOutput, RunResult, Outcome: what a run produces"),
    ("physics", "pure functions in SI, one module per discipline"),
    ("models", "model families chosen by name (κ, shift), each model one file with its "
               "parameters, provenance and derivatives; the CS-PTO speed loop"),
    ("spec", "YAML with lines → validated SI spec, cross-field rules, data files, schema, "
             "provenance"),
    ("sim", "the time-domain simulation: the compiled kernel and what it reads"),
    ("ident", "identification from measured data (multisines, Fast LPM, slip criterion)"),
    ("stages", "one module per pipeline stage, its Needs and its typed result"),
    ("waivers", "accepted findings and what they waive"),
    ("pipeline", "the explicit stage table of each layout; runs the stages in order"),
    ("report", "renderers that only read results: presenters by result type, formats, "
               "tables, figures"),
    ("diff", "what a change did to a design"),
    ("study", "design studies over many designs: sweeps, probabilities, sizing"),
    ("cli", "parse → build → run → exit code, one module per command; the paths in and out, "
            "parallel and cached runs"),
    ("__main__", "python -m cvtsize"),
)

#: unit → its rank (0 is the bottom)
RANK = {name: i for i, (name, _) in enumerate(LAYERS)}
