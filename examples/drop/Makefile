# The same example through pkg-config (PKG_CONFIG_PATH=PREFIX/lib/pkgconfig):
#   make -C examples/drop                          against the whole library (impactdem)
#   make -C examples/drop MODULE=impactdem-engine  against the engine alone
MODULE ?= impactdem
CFLAGS ?= -O2 -Wall -Wextra

drop: drop.c
	$(CC) $(CFLAGS) -o $@ drop.c $$(pkg-config --cflags --libs $(MODULE))

clean:
	rm -f drop
