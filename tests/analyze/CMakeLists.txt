# Tests of analyze (added as they land).
