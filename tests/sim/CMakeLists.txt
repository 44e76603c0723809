# Tests of sim (added as they land).
