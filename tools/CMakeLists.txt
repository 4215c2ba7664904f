palace_add_tool(palace_cmod SOURCES palace_cmod.cpp DEPS palace::core)
