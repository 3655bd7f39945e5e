"""Named numerical defaults, in one place (issue 23): read by the spec rules and the stages,
and shown in the report's assumptions table.  Names are prefixed by the part of the tool
that reads them (``CONTROL_…``, ``SIM_…``), as python-control's ``config.defaults``.

Nothing here imports anything: a default is a number (or a tuple of numbers) in SI, with a
comment saying what it is and why it has this value.
"""
