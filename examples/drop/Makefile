# The same example through pkg-config (PKG_CONFIG_PATH=PREFIX/lib/pkgconfig):
#   make -C examples/drop            against the whole library (impactdem)
#   make -C examples/drop PC=impactdem-engine   against the engine alone
PC ?= impactdem
CFLAGS ?= -O2 -Wall -Wextra

drop: drop.c
	$(CC) $(CFLAGS) -o $@ drop.c $$(pkg-config --cflags --libs $(PC))

clean:
	rm -f drop
