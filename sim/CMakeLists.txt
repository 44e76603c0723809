# grancorr_sim: the Contact Dynamics simulator library, and grancorr-sim. Uses formats only.
# (Sources are added as they land.)
