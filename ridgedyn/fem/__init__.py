"""ridgedyn/fem"""
