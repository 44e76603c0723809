# Tests of integration (added as they land).
