# Tests of bench (added as they land).
