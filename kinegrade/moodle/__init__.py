"""Moodle: ``kinegrade export moodle``, a question bank in Moodle XML (:mod:`.export`)."""
