# libFuzzer targets (preset fuzz)
