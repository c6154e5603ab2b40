"""Linear stability of the coupled wheelset/track/contact system (issue 13)."""
