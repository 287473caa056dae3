"""ridgedyn/physics"""
