"""The numerical tolerances, named for what they are for; every module takes them from here."""

__all__ = ["SLACK", "ROUNDING", "MIN_IMPROVEMENT", "MIN_EXTENT", "MIN_SPAN", "VALIDATION_TOLERANCE"]

#: slack of the feasibility tests of the simulator and the algorithms (load within the capacity,
#: back by the end of the day): what fits but for floating-point rounding fits
SLACK = 1e-9

#: a ratio within this of an integer counts as that integer when it is rounded up or down
#: (vehicles needed for a total demand, the capacity left for PyVRP's integer loads)
ROUNDING = 1e-9

#: the least decrease of a plan's length that counts as an improvement (a tie keeps the plan)
MIN_IMPROVEMENT = 1e-9

#: the least extent of the known day's bounding box, so that a day of one point still has a scale
MIN_EXTENT = 1e-9

#: the least width of a search-space dimension that PSO scales velocities by
MIN_SPAN = 1e-12

#: the validator's absolute slack on times, loads and (relative above 1) distances: looser than
#: SLACK, since schedules may come back from a JSON file with rounded numbers
VALIDATION_TOLERANCE = 1e-6
