# closed-loop tests
