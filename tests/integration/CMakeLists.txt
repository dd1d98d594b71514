# integration tests: real service processes over real DDS
