"""Renderers: they only read a RunResult (terminal, markdown, JSON)."""
