// A shared library that is not a skygraph plugin (no SKYGRAPH_PLUGIN entry).
extern "C" int not_a_plugin() { return 42; }
