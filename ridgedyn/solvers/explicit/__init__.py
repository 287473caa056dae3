"""ridgedyn/solvers/explicit"""
