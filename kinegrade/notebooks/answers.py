"""Answers read back from a student's kernel: the grader's answer records (:mod:`kinegrade.grader.records`)."""

from ..grader.records import MAX_TEXT, decode, read_records

__all__ = ["decode", "read_records", "MAX_TEXT"]
