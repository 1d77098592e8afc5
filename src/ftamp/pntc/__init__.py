"""pntc"""
