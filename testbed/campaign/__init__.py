"""The whole calibration loop in one command: ``python -m testbed.campaign``.

plan → simulate the measurements → identify → validate by Monte-Carlo → render → report, each stage
writing its files atomically into one results folder so that an interrupted campaign resumes.
"""
