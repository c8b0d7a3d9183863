// Edit-mode tests of the importer (Unity Test Framework). They import a fixture the test writes
// nowhere: point ABTF_TEST_FILE at an .abtf file (e.g. target/unity-sample/abtf-panel.abtf) copied
// under Assets/, or they are skipped. The test command only compiles them.

using System.IO;
using Abtf.Editor;
using NUnit.Framework;
using UnityEditor;
using UnityEngine;

namespace Abtf.Tests.Editor
{
    public class AbtfImporterTests
    {
        private const string Fixture = "Assets/AbtfTestFixture.abtf";

        [Test]
        public void ImportsAMaterialWithTextureArrays()
        {
            string source = System.Environment.GetEnvironmentVariable("ABTF_TEST_FILE");
            if (string.IsNullOrEmpty(source) || !File.Exists(source))
            {
                Assert.Ignore("set ABTF_TEST_FILE to an .abtf file");
                return;
            }
            File.Copy(source, Fixture, true);
            try
            {
                AssetDatabase.ImportAsset(Fixture, ImportAssetOptions.ForceSynchronousImport);
                var material = AssetDatabase.LoadAssetAtPath<Material>(Fixture);
                Assert.IsNotNull(material, "the main object is the material");
                var info = AssetDatabase.LoadAssetAtPath<AbtfMaterialInfo>(Fixture);
                Assert.IsNotNull(info);
                Assert.Greater(info.layerCount, 1);
                Assert.IsNotNull(material.GetTexture("_AbtfLayers0") as Texture2DArray);
                var importer = (AbtfImporter)AssetImporter.GetAtPath(Fixture);
                Assert.AreEqual(AbtfImportFormat.FileFormat, importer.textureFormat);
            }
            finally
            {
                AssetDatabase.DeleteAsset(Fixture);
            }
        }

        [Test]
        public void ACorruptFileLogsTheNativeMessage()
        {
            File.WriteAllBytes(Fixture, new byte[] { 0x41, 0x42, 0x54, 0x46, 0, 1, 2, 3 });
            try
            {
                UnityEngine.TestTools.LogAssert.Expect(LogType.Error, new System.Text.RegularExpressions.Regex("abtf_open"));
                AssetDatabase.ImportAsset(Fixture, ImportAssetOptions.ForceSynchronousImport);
                Assert.IsNull(AssetDatabase.LoadAssetAtPath<Material>(Fixture));
            }
            finally
            {
                AssetDatabase.DeleteAsset(Fixture);
            }
        }
    }
}
