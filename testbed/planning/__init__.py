"""Measurement pose planning (seed Section 3): the problem, its objective, plans and planners."""
