"""ridgedyn/analysis"""
