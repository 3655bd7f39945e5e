"""One presenter module per stage result type: ``tables(result)`` and ``plots(result)``."""
