# The text helpers shared by the server and the client.
atlas_add_test(test_common SOURCES printable_test.cc LIBS atlas_common)
