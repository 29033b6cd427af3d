"""kinegrade.grader: parsing, comparison and mistake diagnosis of student answers."""
