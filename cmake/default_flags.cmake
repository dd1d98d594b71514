# Loaded by project() through CMAKE_USER_MAKE_RULES_OVERRIDE, after the compiler's defaults and
# before the cache is written: the defaults of the flag cache entries (a user's -D still wins).
set(CMAKE_C_FLAGS_RELWITHDEBINFO_INIT "-O2 -g1 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO_INIT "-O2 -g1 -DNDEBUG")
