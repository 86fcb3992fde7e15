# firmware/: dglogd, the onboard logger (issue 4).
