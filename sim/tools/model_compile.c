/* model-compile: an MJCF model compiled once, at build time, into MuJoCo's binary format (MJB),
 * which the plant loads in microseconds where parsing and compiling the XML takes milliseconds
 * per run (docs/plant.md, "Model files"). The MJB holds the compiled mjModel as is, so a run
 * on it is the run on the XML, bit for bit.
 *
 * usage: model-compile MODEL.xml OUT.mjb */
#include <stdio.h>

#include <mujoco/mujoco.h>

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr,
                "usage: model-compile MODEL.xml OUT.mjb (compiles the MJCF model to MuJoCo's "
                "binary format)\n");
        return 2;
    }
    char err[1000] = "";
    mjModel *m = mj_loadXML(argv[1], NULL, err, sizeof err);
    if (!m) {
        fprintf(stderr, "model-compile: %s: %s\n", argv[1], err);
        return 1;
    }
    mj_saveModel(m, argv[2], NULL, 0);
    mj_deleteModel(m);
    /* mj_saveModel reports a failure only as a MuJoCo warning: check the file loads */
    mjModel *back = mj_loadModel(argv[2], NULL);
    if (!back) {
        fprintf(stderr, "model-compile: %s: could not write or read back the binary model\n",
                argv[2]);
        return 1;
    }
    mj_deleteModel(back);
    return 0;
}
