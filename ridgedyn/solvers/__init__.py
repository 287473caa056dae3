"""ridgedyn/solvers"""
