# grancorr_analyze: the analysis library, and grancorr-analyze. Uses formats only.
# (Sources are added as they land.)
