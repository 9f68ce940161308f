# mk/install.mk - install, uninstall and their test, included by the
# Makefile after its variables.
#
#   make install [PREFIX=/usr/local] [DESTDIR=]
#       BINDIR      zalpha, zalpha-fb
#       LIBDIR      libzalpha.a
#       INCLUDEDIR  zalpha/*.h: the public headers (include/*.h); they
#                   include each other by relative name, and zalpha.pc's
#                   Cflags is -I$(INCLUDEDIR)/zalpha: a program includes
#                   "zalpha.h" whether built in the tree or installed
#       PKGCONFIGDIR zalpha.pc (LIBDIR/pkgconfig), from mk/zalpha.pc.in
#       MANDIR      man1/zalpha.1, man1/zalpha-fb.1, man5/zalpha-scene.5
#   make uninstall     removes exactly those files (with the same variables),
#                      and INCLUDEDIR/zalpha when nothing else is in it
#   make install-test  tools/install_test.sh: installs into a temporary
#                      DESTDIR, builds tests/install/render_ppm.c against it
#                      with pkg-config, compares its image with the tree's,
#                      uninstalls
#
# The version is ZA_VERSION in include/za_version.h, read from there.

za_install_saved_goal := $(.DEFAULT_GOAL)

PREFIX       ?= /usr/local
BINDIR       ?= $(PREFIX)/bin
LIBDIR       ?= $(PREFIX)/lib
INCLUDEDIR   ?= $(PREFIX)/include
MANDIR       ?= $(PREFIX)/share/man
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
INSTALL      ?= install

ZA_VERSION := $(shell sed -n 's/^.define ZA_VERSION "\([^"]*\)"$$/\1/p' include/za_version.h)
ifeq ($(ZA_VERSION),)
$(error include/za_version.h: no ZA_VERSION "X.Y.Z" line)
endif

PUBLIC_HDR := $(wildcard include/*.h)
MAN1       := man/zalpha.1 man/zalpha-fb.1
MAN5       := man/zalpha-scene.5
ZA_PC      := $(B)/zalpha.pc

# What install puts where, as uninstall removes it.
ZA_INSTALLED := $(DESTDIR)$(BINDIR)/zalpha $(DESTDIR)$(BINDIR)/zalpha-fb \
                $(DESTDIR)$(LIBDIR)/libzalpha.a \
                $(PUBLIC_HDR:include/%=$(DESTDIR)$(INCLUDEDIR)/zalpha/%) \
                $(DESTDIR)$(PKGCONFIGDIR)/zalpha.pc \
                $(MAN1:man/%=$(DESTDIR)$(MANDIR)/man1/%) $(MAN5:man/%=$(DESTDIR)$(MANDIR)/man5/%)

.PHONY: install uninstall install-test za-pc-force

# A directory under PREFIX is written ${prefix}/..., so the file stays
# right when the tree is moved (and under PKG_CONFIG_SYSROOT_DIR).
za_pc_dir = $(patsubst $(PREFIX)/%,$${prefix}/%,$(1))

# Rewritten on every install: PREFIX and the directories may change.
$(ZA_PC): mk/zalpha.pc.in include/za_version.h za-pc-force
	@mkdir -p $(@D)
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(call za_pc_dir,$(LIBDIR))|' \
	    -e 's|@INCLUDEDIR@|$(call za_pc_dir,$(INCLUDEDIR))|' -e 's|@VERSION@|$(ZA_VERSION)|' \
	    mk/zalpha.pc.in >$@.tmp && mv $@.tmp $@

install: $(ZALPHA) $(ZALPHA_FB) $(CORE_LIB) $(ZA_PC)
	$(INSTALL) -d "$(DESTDIR)$(BINDIR)" "$(DESTDIR)$(LIBDIR)" "$(DESTDIR)$(PKGCONFIGDIR)" \
	  "$(DESTDIR)$(INCLUDEDIR)/zalpha" "$(DESTDIR)$(MANDIR)/man1" "$(DESTDIR)$(MANDIR)/man5"
	$(INSTALL) -m 755 $(ZALPHA) $(ZALPHA_FB) "$(DESTDIR)$(BINDIR)"
	$(INSTALL) -m 644 $(CORE_LIB) "$(DESTDIR)$(LIBDIR)"
	$(INSTALL) -m 644 $(PUBLIC_HDR) "$(DESTDIR)$(INCLUDEDIR)/zalpha"
	$(INSTALL) -m 644 $(ZA_PC) "$(DESTDIR)$(PKGCONFIGDIR)"
	$(INSTALL) -m 644 $(MAN1) "$(DESTDIR)$(MANDIR)/man1"
	$(INSTALL) -m 644 $(MAN5) "$(DESTDIR)$(MANDIR)/man5"

uninstall:
	rm -f $(ZA_INSTALLED)
	@d="$(DESTDIR)$(INCLUDEDIR)/zalpha"; [ ! -d "$$d" ] || rmdir "$$d" 2>/dev/null || \
	  echo "uninstall: $$d kept: it holds files zalpha did not install"

install-test: setup $(ZALPHA) $(ZALPHA_FB) $(CORE_LIB) $(BOARD_DIR)/screen_check
	@MAKE="$(MAKE)" B="$(B)" CC="$(CC)" tools/install_test.sh

.DEFAULT_GOAL := $(za_install_saved_goal)
