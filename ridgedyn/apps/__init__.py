"""ridgedyn/apps"""
